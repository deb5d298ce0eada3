#include "solver_learner/learner.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/meters.h"
#include "common/dds/dds.h"
#include "common/nn/nn.h"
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

class Learner {
 public:
  Learner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run();

 private:
  Status Publish();
  void Report(bool final);
  void TraceUpdate(const UpdateStats& st, const MinMeanMax& lag);

  const Config& cfg_;
  LearnerFlags flags_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  int batch_size_ = 0, unroll_length_ = 0, publish_every_ = 1;
  int64_t max_updates_ = 0;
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

  int64_t unknown_version_ = 0;
  int64_t updates_at_start_ = 0;
  // Reporting (since the last report).
  process::Cadence report_;
  MinMeanMax lag_, loss_total_, loss_policy_, loss_baseline_, loss_entropy_, entropy_, grad_norm_, rho_;
  MinMeanMax value_, queue_wait_;
  RateMeter ups_meter_, fps_meter_;
  double start_s_ = 0.0, train_s_ = 0.0, wait_s_ = 0.0;
};

Status Learner::Init() {
  // Ranges are checked by the config schema.
  batch_size_ = static_cast<int>(cfg_.Int("learner.batch_size"));
  unroll_length_ = static_cast<int>(cfg_.Int("actor.unroll_length"));
  publish_every_ = static_cast<int>(cfg_.Int("learner.publish_every"));
  max_updates_ = cfg_.Int("learner.max_updates");
  report_ = process::Cadence(cfg_.Float("metrics.report_interval_s"));

  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::Start(cfg_, "solver_learner", 0, /*indexed=*/false));
  nn::SetNumThreads(static_cast<int>(cfg_.Int("learner.threads")));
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
                      batch_size_};
  batch_.emplace(shape_);
  trained_goals_.emplace(spec.goal.low, spec.goal.high);
  if (cfg_.Bool("learner.update_trace")) {
    SSC_ASSIGN_OR_RETURN(MetricsWriter w, MetricsWriter::Open(rt_->run_dir().path() + "/solver_learner.updates.jsonl"));
    update_trace_.emplace(std::move(w));
  }

  ckpt_.emplace(rt_->run_dir(), "solver", static_cast<int>(cfg_.Int("learner.keep_checkpoints")),
                cfg_.Float("learner.checkpoint_interval_s"), cfg_.Int("learner.checkpoint_every_updates"));
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    log::Info("resumed from checkpoint: update {}, {} frames", trainer_->updates(), trainer_->frames());
  }
  updates_at_start_ = trainer_->updates();

  SSC_ASSIGN_OR_RETURN(auto tr, rt_->node().TrajectoryReader(shape_));
  traj_reader_.emplace(std::move(tr));
  SSC_ASSIGN_OR_RETURN(auto pw, process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSolver, "solver"));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(
                                    *rt_, {spec.height, spec.width, spec.channels, env::kConditioningSize, spec.goal.dim}));
  episodes_.emplace(std::move(er));
  log::Info("solver_learner run {:016x}: {} ({}x{}x{}), batch {} x unroll {}, {} parameters", rt_->run_id(),
            spec.name, spec.height, spec.width, spec.channels, batch_size_, unroll_length_,
            trainer_->store().num_floats());
  return Status::Ok();
}

Status Learner::Publish() {
  const nn::ParamStore& store = trainer_->store();
  return params_->Publish(trainer_->updates(), store.values(), store.layout_hash());
}

void Learner::TraceUpdate(const UpdateStats& st, const MinMeanMax& lag) {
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

void Learner::Report(bool final) {
  const double now = MonotonicSeconds();
  report_.Mark(now);
  const double ups = ups_meter_.Take(trainer_->updates(), now);
  const double fps = fps_meter_.Take(trainer_->frames(), now);
  const double elapsed = std::max(1e-9, now - start_s_);
  JsonObject m;
  // Seconds since start at full precision ("t", unix seconds, is printed with 6 digits).
  m.Add("elapsed_s", now - start_s_)
      .Add("updates", trainer_->updates())
      .Add("version", params_->published_version())
      .Add("frames", trainer_->frames())
      .Add("updates_per_s", ups)
      .Add("frames_per_s", fps)
      .Add("policy_lag", lag_.Json())
      .Add("loss", JsonObject()
                       .Add("total", loss_total_.mean())
                       .Add("policy", loss_policy_.mean())
                       .Add("baseline", loss_baseline_.mean())
                       .Add("entropy", loss_entropy_.mean()))
      .Add("entropy", entropy_.mean())
      .Add("grad_norm", grad_norm_.mean())
      .Add("rho", rho_.mean())
      .Add("value", value_.mean())
      .Add("batch_wait_s", queue_wait_.mean())
      .Add("train_fraction", train_s_ / elapsed)
      .Add("episodes", episodes_->received())
      .Add("trained_goals", trained_goals_->Json())
      .Add("rejected_unknown_version", unknown_version_);
  success_.AddTo(m);
  if (final) m.Add("final", true);
  log::Info("update {} ({:.1f}/s, {:.0f} frames/s) lag {:.1f} [{:.0f},{:.0f}] loss {:.3f} entropy {:.3f} success{}",
            trainer_->updates(), ups, fps, lag_.mean(), lag_.min(), lag_.max(), loss_total_.mean(), entropy_.mean(),
            success_.ProgressText());
  rt_->Report(std::move(m));
  success_.Reset();
  trained_goals_->Reset();
  for (MinMeanMax* s : {&lag_, &loss_total_, &loss_policy_, &loss_baseline_, &loss_entropy_, &entropy_,
                            &grad_norm_, &rho_, &value_, &queue_wait_}) {
    s->Reset();
  }
}

Status Learner::Run() {
  SSC_RETURN_IF_ERROR(Publish());  // actors start with the current parameters
  start_s_ = MonotonicSeconds();
  report_.Mark(start_s_);
  ups_meter_ = RateMeter(start_s_);
  fps_meter_ = RateMeter(start_s_);
  ups_meter_.Take(trainer_->updates(), start_s_);
  fps_meter_.Take(trainer_->frames(), start_s_);
  const auto tally = [this](const dds::EpisodeResult& e) { success_.Add(e.goal_source, e.reward, e.reward > 0.5f); };
  const auto make_ckpt = [this] { return trainer_->MakeCheckpoint(); };
  std::vector<dds::Loaned<dds::Trajectory>> loans;
  Status result = Status::Ok();
  double batch_start = MonotonicSeconds();
  while (!process::Runtime::StopRequested() && (max_updates_ == 0 || trainer_->updates() < max_updates_)) {
    // Fill the batch; any actor, any run: each trajectory carries its own initial state.
    const int before = static_cast<int>(loans.size());
    Result<int> n = traj_reader_->Take(loans, batch_size_ - before, 1.0);
    if (!n.ok()) {
      if (n.status().code() != StatusCode::kCancelled) result = n.status();
      break;
    }
    // Drop trajectories acted with unknown (pre-learner) parameters.
    for (size_t i = static_cast<size_t>(before); i < loans.size();) {
      if (loans[i]->policy_version < 0) {
        if (unknown_version_++ == 0) log::Warn("dropping trajectories with policy_version < 0 (actors acting before parameters)");
        loans.erase(loans.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    if (static_cast<int>(loans.size()) >= batch_size_) {
      const double t_batch = MonotonicSeconds();
      queue_wait_.Add(t_batch - batch_start);
      wait_s_ += t_batch - batch_start;
      const int64_t version = trainer_->updates();
      MinMeanMax batch_lag;
      for (int b = 0; b < batch_size_; ++b) {
        const dds::Trajectory& t = loans[static_cast<size_t>(b)].get();
        batch_->SetColumn(b, ViewOf(t));
        trained_goals_->Add(dds::AsSpan(t.goals), unroll_length_);
        const double lag = static_cast<double>(version - t.policy_version);
        lag_.Add(lag);
        batch_lag.Add(lag);
      }
      loans.clear();  // returns the loans to the reader
      const UpdateStats st = trainer_->Update(*batch_);
      train_s_ += MonotonicSeconds() - t_batch;
      loss_total_.Add(st.total_loss);
      loss_policy_.Add(st.loss.policy_loss);
      loss_baseline_.Add(st.loss.baseline_loss);
      loss_entropy_.Add(st.loss.entropy_loss);
      entropy_.Add(st.loss.mean_entropy);
      grad_norm_.Add(st.grad_norm);
      rho_.Add(st.loss.mean_rho);
      value_.Add(st.loss.mean_value);
      if (update_trace_) TraceUpdate(st, batch_lag);
      if (!std::isfinite(st.total_loss)) {
        result = Internal("non-finite loss at update " + std::to_string(trainer_->updates()));
        break;
      }
      if (trainer_->updates() % publish_every_ == 0) {
        if (Status s = Publish(); !s.ok()) log::Warn("publishing parameters: {}", s.message());
      }
      SSC_RETURN_IF_ERROR(ckpt_->MaybeSave(trainer_->updates(), make_ckpt));
      batch_start = MonotonicSeconds();
    }
    if (Result<int64_t> d = episodes_->Drain(tally); !d.ok() && d.status().code() != StatusCode::kCancelled) {
      result = d.status();
      break;
    }
    if (report_.Due(MonotonicSeconds())) Report(false);
  }
  loans.clear();
  (void)episodes_->Drain(tally);
  if (params_->published_version() != trainer_->updates()) (void)Publish();
  Report(true);
  SSC_RETURN_IF_ERROR(ckpt_->Save(trainer_->updates(), trainer_->MakeCheckpoint(),
                                  process::Runtime::StopRequested() ? "shutdown" : "end"));
  params_->WaitForAcks(1.0);
  log::Info("solver_learner stopping at update {} ({} this run)", trainer_->updates(),
            trainer_->updates() - updates_at_start_);
  return result;
}

}  // namespace

Status RunSolverLearner(const Config& cfg, const LearnerFlags& flags) {
  return process::RunRole(std::make_unique<Learner>(cfg, flags), "solver_learner DDS teardown");
}

}  // namespace ssc::solver
