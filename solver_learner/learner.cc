#include "solver_learner/learner.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/meters.h"
#include "common/dds/dds.h"
#include "common/nn/nn.h"
#include "common/process/learner_loop.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "solver_learner/trainer.h"

namespace ssc::solver {
namespace {

using dds::ViewOf;  // a received trajectory as the batch takes it

// Where in the goal box the trained steps' goals lie: per goal dimension, the fraction of
// trained steps in each of kBins equal bins of [low, high]. Shows what the solver trains on
// (eval episodes are never published, so they never appear here).
class GoalHistogram {
 public:
  static constexpr int kBins = 10;
  GoalHistogram(std::vector<float> low, std::vector<float> high)
      : low_(std::move(low)), high_(std::move(high)), counts_(low_.size() * kBins, 0.0) {}
  // The goals in force at the T trained steps of one trajectory ((T+1) x G values).
  void Add(std::span<const float> goals, int steps) {
    const size_t G = low_.size();
    for (int t = 0; t < steps; ++t) {
      for (size_t d = 0; d < G; ++d) {
        const double u = (goals[static_cast<size_t>(t) * G + d] - low_[d]) / (high_[d] - low_[d]);
        const int bin = std::clamp(static_cast<int>(u * kBins), 0, kBins - 1);
        counts_[d * kBins + static_cast<size_t>(bin)] += 1.0;
      }
    }
    total_ += steps;
  }
  JsonObject Json() const {
    JsonObject o;
    for (size_t d = 0; d < low_.size(); ++d) {
      std::vector<double> f(kBins);
      for (int b = 0; b < kBins; ++b) f[static_cast<size_t>(b)] = total_ > 0 ? counts_[d * kBins + static_cast<size_t>(b)] / total_ : 0.0;
      o.Add(std::to_string(d), f);
    }
    return o;
  }
  void Reset() {
    std::fill(counts_.begin(), counts_.end(), 0.0);
    total_ = 0;
  }

 private:
  std::vector<float> low_, high_;
  std::vector<double> counts_;
  double total_ = 0;
};

class SolverLearner : public process::Learner {
 public:
  SolverLearner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run() { return process::LearnerLoop(*this, LoopOptions(), *params_, *rt_, *ckpt_).Run(); }

  int64_t steps() const override { return trainer_->updates(); }
  Result<process::Fetched> Fetch(Meters& meters) override;
  process::StepStats Step() override;
  process::ParamsView Params() override {
    const nn::ParamStore& store = trainer_->store();
    return {store.values(), store.layout_hash()};
  }
  nn::Checkpoint MakeCheckpoint() const override { return trainer_->MakeCheckpoint(); }
  std::string Report(const process::ReportInfo& info, JsonObject& record) override;
  Status Finish(Meters& meters) override;

 private:
  process::LearnerLoopOptions LoopOptions() const;
  void Tally(const dds::EpisodeResult& e) { success_.Add(e.goal_source, e.reward, e.reward > 0.5f); }
  void TraceUpdate(const UpdateStats& st, const MinMeanMax& lag);

  const Config& cfg_;
  LearnerFlags flags_;
  LearnerOptions options_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  int unroll_length_ = 0;
  BatchShape shape_;
  std::unique_ptr<SolverTrainer> trainer_;
  std::optional<process::Checkpointer> ckpt_;
  std::optional<TrajectoryBatch> batch_;
  std::optional<GoalHistogram> trained_goals_;
  std::optional<MetricsWriter> update_trace_;  // learner.update_trace: one line per update

  std::optional<dds::TopicReader<dds::Trajectory>> traj_reader_;
  std::optional<process::ParamPublisher> params_;
  std::optional<process::EpisodeResultStream> episodes_;
  process::SuccessBySource success_;
  std::vector<dds::Loaned<dds::Trajectory>> loans_;  // the batch being filled

  // Flow control (credits.h).
  void PublishCredits(double now, bool changed);
  std::optional<dds::TopicWriter<dds::Credits>> credits_writer_;
  std::optional<dds::CreditLedger> ledger_;
  std::vector<dds::ActorCredit> credit_entries_;
  uint64_t credit_sequence_ = 0;
  double credits_sent_s_ = -1.0;
  int64_t actor_runs_ = 0;

  int64_t unknown_version_ = 0;
  int64_t frames_at_start_ = 0;
  std::optional<double> batch_start_;  // when the loop started waiting for the next batch
  std::optional<RateMeter> fps_meter_;  // from the loop's start (the first report)
};

Status SolverLearner::Init() {
  SSC_ASSIGN_OR_RETURN(options_, LearnerKeys().Read(cfg_));
  // The actors' unroll length: read by name, as the learner links nothing of the actor.
  unroll_length_ = static_cast<int>(cfg_.Int("actor.unroll_length"));

  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::StartSingle(cfg_, "solver_learner"));
  nn::SetNumThreads(options_.threads);
  SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg_.Str("env.name"), cfg_.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(models::SolverNetConfig net_config,
                       models::SolverNetConfig::FromConfig(cfg_, spec.height, spec.width, spec.channels,
                                                           spec.num_actions, spec.goal.dim, spec.goal.low,
                                                           spec.goal.high));
  SSC_ASSIGN_OR_RETURN(TrainerOptions options, TrainerOptions::FromConfig(cfg_));
  trainer_ = std::make_unique<SolverTrainer>(net_config, options, rt_->Seed(0x50171E4));
  shape_ = BatchShape{{.unroll_length = unroll_length_, .height = spec.height, .width = spec.width,
                       .channels = spec.channels, .num_actions = spec.num_actions, .goal_dim = spec.goal.dim,
                       .state_size = trainer_->net().state_size()},
                      options_.batch_size};
  batch_.emplace(shape_);
  trained_goals_.emplace(spec.goal.low, spec.goal.high);
  if (options_.update_trace) {
    SSC_ASSIGN_OR_RETURN(MetricsWriter w, MetricsWriter::Open(rt_->run_dir().path() + "/solver_learner.updates.jsonl"));
    update_trace_.emplace(std::move(w));
  }

  ckpt_.emplace(rt_->run_dir(), "solver", options_.keep_checkpoints, options_.checkpoint_interval_s,
                options_.checkpoint_every_updates);
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    log::Info("resumed from checkpoint: update {}, {} frames", trainer_->updates(), trainer_->frames());
  }
  frames_at_start_ = trainer_->frames();

  SSC_ASSIGN_OR_RETURN(auto tr, rt_->node().TrajectoryReader(shape_, process::GoalBoxOf(spec)));
  traj_reader_.emplace(std::move(tr));
  // Credits after the trajectory reader: an actor that hears of this learner finds it matched.
  // The actors' round (actor.num_envs) and queue are read by name, as the learner links
  // nothing of the actor; their trajectories' env_index corrects the round per actor.
  ledger_.emplace(dds::CreditBudget{
      .unrolls = static_cast<int64_t>(std::ceil(options_.credit_batches * options_.batch_size)),
      .per_actor = cfg_.Int("transport.trajectory_queue"),
      .default_round = static_cast<int>(cfg_.Int("actor.num_envs")),
      .expire_s = options_.credit_expire_s});
  SSC_ASSIGN_OR_RETURN(auto cw, rt_->node().CreditsWriter());
  credits_writer_.emplace(std::move(cw));
  SSC_ASSIGN_OR_RETURN(auto pw, process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSolver, "solver"));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(*rt_, process::EpisodeShapeOf(spec)));
  episodes_.emplace(std::move(er));
  log::Info("solver_learner run {:016x}: {} ({}x{}x{}), batch {} x unroll {}, {} parameters", rt_->run_id(),
            spec.name, spec.height, spec.width, spec.channels, options_.batch_size, unroll_length_,
            trainer_->store().num_floats());
  return Status::Ok();
}

process::LearnerLoopOptions SolverLearner::LoopOptions() const {
  process::LearnerLoopOptions o{.role = "solver_learner",
                                .step_noun = "update",
                                .loss_noun = "loss",
                                .params_noun = "parameters",
                                .max_steps = options_.max_updates,
                                .publish_every = options_.publish_every,
                                .report_interval_s = cfg_.Float("metrics.report_interval_s"),
                                // A window without an update reports 0 (the setter learner: null),
                                // as these records always have.
                                .meters = Meters(Meters::Empty::kZero)};
  o.meters.Declare("policy_lag", Meters::Show::kMinMeanMax);
  for (const char* name : {"loss.total", "loss.policy", "loss.baseline", "loss.entropy", "entropy", "grad_norm", "rho",
                           "value", "batch_wait_s"}) {
    o.meters.Declare(name);
  }
  return o;
}

Result<process::Fetched> SolverLearner::Fetch(Meters& /*meters*/) {
  if (!batch_start_) batch_start_ = MonotonicSeconds();
  // Fill the batch; any actor, any run: each trajectory carries its own initial state.
  const size_t before = loans_.size();
  if (Result<int> n = traj_reader_->Take(loans_, options_.batch_size - static_cast<int>(before), 1.0); !n.ok()) {
    return n.status();
  }
  // What was received goes back to the actors as credits before this batch trains, so they act
  // meanwhile.
  const double now = MonotonicSeconds();
  for (size_t i = before; i < loans_.size(); ++i) {
    const dds::Trajectory& t = loans_[i].get();
    if (ledger_->OnReceived(t.actor_id, t.run_id, t.sequence, t.env_index, now)) {
      ++actor_runs_;
      log::Info("actor {} run {:016x} joined: first trajectory sequence {}, policy version {} at update {}",
                t.actor_id, t.run_id, t.sequence, t.policy_version, trainer_->updates());
    }
  }
  PublishCredits(now, ledger_->Allocate(now));
  // Drop trajectories acted with unknown (pre-learner) parameters.
  for (size_t i = before; i < loans_.size();) {
    if (loans_[i]->policy_version < 0) {
      if (unknown_version_++ == 0) log::Warn("dropping trajectories with policy_version < 0 (actors acting before parameters)");
      loans_.erase(loans_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
  SSC_RETURN_IF_ERROR(episodes_->Drain([this](const dds::EpisodeResult& e) { Tally(e); }).status());
  return static_cast<int>(loans_.size()) >= options_.batch_size ? process::Fetched::kReady : process::Fetched::kNotYet;
}

void SolverLearner::PublishCredits(double now, bool changed) {
  if (!changed && credits_sent_s_ >= 0.0 && now - credits_sent_s_ < options_.credit_heartbeat_s) return;
  dds::Credits m{};
  m.learner_run_id = rt_->run_id();
  m.version = trainer_->updates();
  m.sequence = credit_sequence_++;
  m.schema = dds::kSchemaVersion;
  ledger_->Fill(m, credit_entries_);
  // A failed write is retried with the next take (the heartbeat): credits are idempotent.
  if (const Status st = credits_writer_->Write(m); !st.ok()) {
    log::Warn("publishing credits: {}", st.message());
    return;
  }
  credits_sent_s_ = now;
}

process::StepStats SolverLearner::Step() {
  process::StepStats out;
  out.scalars.Reserve(static_cast<size_t>(options_.batch_size) + 9);
  out.scalars.Add("batch_wait_s", MonotonicSeconds() - *batch_start_);
  batch_start_.reset();
  const int64_t version = trainer_->updates();
  MinMeanMax batch_lag;
  for (int b = 0; b < options_.batch_size; ++b) {
    const dds::Trajectory& t = loans_[static_cast<size_t>(b)].get();
    batch_->SetColumn(b, ViewOf(t));
    trained_goals_->Add(dds::AsSpan(t.goals), unroll_length_);
    const double lag = static_cast<double>(version - t.policy_version);
    out.scalars.Add("policy_lag", lag);
    batch_lag.Add(lag);
  }
  loans_.clear();  // returns the loans to the reader
  const UpdateStats st = trainer_->Update(*batch_);
  out.loss = st.total_loss;
  out.scalars.Append({{"loss.total", st.total_loss},
                      {"loss.policy", st.loss.policy_loss},
                      {"loss.baseline", st.loss.baseline_loss},
                      {"loss.entropy", st.loss.entropy_loss},
                      {"entropy", st.loss.mean_entropy},
                      {"grad_norm", st.grad_norm},
                      {"rho", st.loss.mean_rho},
                      {"value", st.loss.mean_value}});
  if (update_trace_) TraceUpdate(st, batch_lag);
  return out;
}

void SolverLearner::TraceUpdate(const UpdateStats& st, const MinMeanMax& lag) {
  // The batch's rewards and episode ends (discount 0) say whether a dip starts in the data or
  // in the update.
  double reward = 0.0;
  int64_t ends = 0;
  for (float r : batch_->rewards) reward += r;
  for (float d : batch_->discounts) ends += d == 0.0f ? 1 : 0;
  JsonObject o;
  o.Add("update", trainer_->updates())
      .Add("frames", trainer_->frames())
      .Add("learning_rate", st.learning_rate)
      .Add("loss", JsonObject()
                       .Add("policy", st.loss.policy_loss)
                       .Add("baseline", st.loss.baseline_loss)
                       .Add("entropy", st.loss.entropy_loss))
      .Add("grad_norm", st.grad_norm)
      .Add("entropy", st.loss.mean_entropy)
      .Add("value", st.loss.mean_value)
      .Add("vs", st.loss.mean_vs)
      .Add("rho", st.loss.mean_rho)
      .Add("clipped_fraction", st.loss.clipped_fraction)
      .Add("lag", lag.Json())
      .Add("reward", reward)
      .Add("episode_ends", ends);
  update_trace_->Write(o);
}

std::string SolverLearner::Report(const process::ReportInfo& info, JsonObject& record) {
  if (!fps_meter_) fps_meter_.emplace(info.start_s).Take(frames_at_start_, info.start_s);
  const double fps = fps_meter_->Take(trainer_->frames(), info.now);
  record.Add("frames", trainer_->frames())
      .Add("frames_per_s", fps)
      .Add("episodes", episodes_->received())
      .Add("trained_goals", trained_goals_->Json())
      .Add("rejected_unknown_version", unknown_version_)
      .Add("credits", JsonObject()
                          .Add("actors", ledger_->runs())
                          .Add("actor_runs", actor_runs_)
                          .Add("circulating", ledger_->circulating())
                          .Add("budget", ledger_->budget())
                          .Add("sequence_gaps", ledger_->gaps()));
  success_.AddTo(record);
  const MinMeanMax& lag = info.meters.Get("policy_lag");
  std::string line = fmt::format(
      "update {} ({:.1f}/s, {:.0f} frames/s) lag {:.1f} [{:.0f},{:.0f}] loss {:.3f} entropy {:.3f} success{}",
      info.steps, info.steps_per_s, fps, lag.mean(), lag.min(), lag.max(), info.meters.Mean("loss.total"),
      info.meters.Mean("entropy"), success_.ProgressText());
  // The monitor's row: the trajectories held for the next batch are the queue; eval success is
  // the headline (kept from an earlier report when this one had no eval episode).
  process::Vitals vitals{.frames_per_s = fps,
                         .version = params_->published_version(),
                         .lag = lag.count() > 0 ? std::optional<double>(lag.mean()) : std::nullopt,
                         .queue = static_cast<int64_t>(loans_.size()),
                         .rejected = {{"unknown_version", unknown_version_}}};
  if (const double eval = success_.tally().success_rate(dds::GoalSourceName(dds::kGoalEval)); eval >= 0.0) {
    vitals.Headline("eval_success", eval);
  }
  rt_->SetVitals(vitals);
  success_.Reset();
  trained_goals_->Reset();
  return line;
}

Status SolverLearner::Finish(Meters& /*meters*/) {
  loans_.clear();
  (void)episodes_->Drain([this](const dds::EpisodeResult& e) { Tally(e); });
  return Status::Ok();
}

}  // namespace

Status RunSolverLearner(const Config& cfg, const LearnerFlags& flags) {
  return process::RunRole(std::make_unique<SolverLearner>(cfg, flags), "solver_learner DDS teardown");
}

}  // namespace ssc::solver
