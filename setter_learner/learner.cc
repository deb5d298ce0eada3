#include "setter_learner/learner.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/rng.h"
#include "common/dds/dds.h"
#include "common/nn/nn.h"
#include "common/process/process.h"
#include "common/rl/stats.h"
#include "env/env_spec.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_metrics.h"
#include "setter_learner/setter_trainer.h"

namespace ssc::setter {
namespace {

// The feasibilities of the density snapshots (the curriculum heat map's rows).
constexpr float kDensityFeasibilities[] = {0.25f, 0.5f, 0.75f};

SetterExample ExampleOf(const dds::EpisodeResult& e, bool keep_observation) {
  SetterExample x;
  const auto goal = dds::AsSpan(e.goal);
  x.goal.assign(goal.begin(), goal.end());
  x.feasibility = e.feasibility;
  x.success = e.reward > 0.5f;
  x.has_achieved_goal = e.has_achieved_goal;
  if (e.has_achieved_goal) {
    const auto a = dds::AsSpan(e.achieved_goal);
    x.achieved_goal.assign(a.begin(), a.end());
  }
  const auto c = dds::AsSpan(e.conditioning);
  x.conditioning.assign(c.begin(), c.end());
  if (keep_observation) {
    const auto o = dds::AsSpan(e.first_observation);
    x.first_observation.assign(o.begin(), o.end());
  }
  const auto d = dds::AsSpan(e.desired_goal);
  x.desired_goal.assign(d.begin(), d.end());
  return x;
}

// Optional value as JSON: null when absent.
void AddOptional(JsonObject& o, std::string_view key, const rl::MinMeanMax& m) {
  if (m.count() > 0) o.Add(key, m.mean());
  else o.Add(key, std::nan(""));
}

class Learner {
 public:
  Learner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run();

 private:
  void Receive(const dds::EpisodeResult& e);
  Status Publish();
  Status WriteDensity();
  void Report(bool final);

  const Config& cfg_;
  LearnerFlags flags_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  std::unique_ptr<SetterTrainer> trainer_;
  std::optional<SetterReplay> replay_;
  std::optional<process::Checkpointer> ckpt_;
  std::optional<process::ParamPublisher> params_;
  std::optional<process::EpisodeResultStream> episodes_;
  Rng rng_;
  int batch_size_ = 0, publish_every_ = 1, density_grid_ = 32;
  int64_t max_updates_ = 0, density_every_ = 0;
  int64_t last_density_step_ = -1;  // step of this run's newest snapshot
  double replay_ratio_ = 1.0;
  bool keep_observation_ = false;
  int64_t steps_at_start_ = 0, added_at_start_ = 0;
  std::optional<SetterExample> last_example_;  // conditions the density snapshots
  std::string density_path_;

  // Since the last report.
  process::Cadence report_;
  process::SuccessBySource success_;
  FeasibilityCalibration calibration_, calibration_total_;
  rl::MinMeanMax judge_loss_, judge_accuracy_, judge_auc_, judge_logit_, validity_, feasibility_, coverage_,
      desirability_, entropy_floor_, total_, entropy_, wasserstein_, setter_lag_, achieved_feasibility_, blend_,
      validity_ess_, support_, support_outside_;
  rl::RateMeter ups_meter_;
  int64_t received_ = 0, eval_skipped_ = 0, invalid_ = 0, without_setter_ = 0;
  double start_s_ = 0.0, train_s_ = 0.0;
};

Status Learner::Init() {
  report_ = process::Cadence(cfg_.Float("metrics.report_interval_s"));
  publish_every_ = static_cast<int>(cfg_.Int("setter.publish_every"));
  max_updates_ = cfg_.Int("setter.max_updates");
  density_every_ = cfg_.Int("setter.density_every_updates");
  density_grid_ = static_cast<int>(cfg_.Int("setter.density_grid"));

  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::Start(cfg_, "setter_learner", 0, /*indexed=*/false));
  nn::SetNumThreads(static_cast<int>(cfg_.Int("learner.threads")));
  SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg_.Str("env.name"), cfg_.Map("env.params")));
  const models::SetterEnvSpec setter_spec = models::SetterEnvSpec::Of(spec);
  SSC_ASSIGN_OR_RETURN(trainer_, SetterTrainer::Create(cfg_, setter_spec, rt_->Seed(0x5E77E4)));
  rng_.Seed(rt_->Seed(0x5E77E5, /*per_run=*/true));
  const SetterOptions& o = trainer_->options();
  batch_size_ = o.batch_size;
  replay_ratio_ = o.replay_ratio;
  replay_.emplace(o.replay_capacity);
  keep_observation_ = trainer_->net_config().conditioning == models::SetterConditioningKind::kResnet;

  ckpt_.emplace(rt_->run_dir(), "setter", static_cast<int>(cfg_.Int("setter.keep_checkpoints")),
                cfg_.Float("setter.checkpoint_interval_s"), /*every_updates=*/0);
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    log::Info("resumed from checkpoint: step {}", trainer_->steps());
  }
  steps_at_start_ = trainer_->steps();
  density_path_ = rt_->run_dir().path() + "/setter_density.jsonl";

  SSC_ASSIGN_OR_RETURN(auto pw, process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSetter,
                                                                trainer_->net_config().ParamsModel()));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(
                                    *rt_, {spec.height, spec.width, spec.channels, env::kConditioningSize, spec.goal.dim}));
  episodes_.emplace(std::move(er));
  log::Info("setter_learner run {:016x}: {} (goal dim {}), conditioning {}, batch {}, replay {}, {} setter parameters",
            rt_->run_id(), spec.name, spec.goal.dim, models::SetterConditioningName(trainer_->net_config().conditioning),
            batch_size_, o.replay_capacity, trainer_->PublishBlob().size());
  return Status::Ok();
}

void Learner::Receive(const dds::EpisodeResult& e) {
  ++received_;
  success_.Add(e.goal_source, e.reward, e.reward > 0.5f);
  // Eval episodes measure the solver; they never train the judge or the setter.
  if (e.goal_source == dds::kGoalEval) {
    ++eval_skipped_;
    return;
  }
  if (e.goal_source == dds::kGoalSetter) {
    calibration_.Add(e.feasibility, e.reward > 0.5f);
    calibration_total_.Add(e.feasibility, e.reward > 0.5f);
    if (e.setter_version >= 0) setter_lag_.Add(static_cast<double>(trainer_->steps() - e.setter_version));
  } else {
    ++without_setter_;
  }
  SetterExample x = ExampleOf(e, keep_observation_);
  if (const Status st = trainer_->Validate(x); !st.ok()) {
    if (invalid_++ == 0) log::Warn("dropping episode results the setter cannot use: {}", st.message());
    return;
  }
  last_example_ = x;
  replay_->Add(std::move(x));
}

Status Learner::Publish() {
  const std::vector<float> blob = trainer_->PublishBlob();
  return params_->Publish(trainer_->steps(), blob, trainer_->publish_layout_hash());
}

Status Learner::WriteDensity() {
  if (trainer_->net_config().flow.goal_dim != 2) return Status::Ok();
  const bool conditioned = trainer_->net_config().conditioning != models::SetterConditioningKind::kNone;
  if (conditioned && !last_example_) return Status::Ok();
  SSC_ASSIGN_OR_RETURN(std::vector<float> grid,
                       trainer_->DensityGrid(density_grid_, kDensityFeasibilities,
                                             last_example_ ? &*last_example_ : nullptr));
  const auto& flow = trainer_->net_config().flow;
  const size_t cells = static_cast<size_t>(density_grid_) * static_cast<size_t>(density_grid_);
  JsonObject line;
  line.Add("t", WallSeconds()).Add("step", trainer_->steps()).Add("received", replay_->total_added()).Add("n", density_grid_);
  line.Add("low", std::vector<double>(flow.low.begin(), flow.low.end()))
      .Add("high", std::vector<double>(flow.high.begin(), flow.high.end()));
  JsonObject by_f;
  for (size_t k = 0; k < std::size(kDensityFeasibilities); ++k) {
    std::vector<double> d(grid.begin() + static_cast<std::ptrdiff_t>(k * cells),
                          grid.begin() + static_cast<std::ptrdiff_t>((k + 1) * cells));
    by_f.Add(fmt::format("f{:03.0f}", 100.0 * kDensityFeasibilities[k]), d);
  }
  line.Add("density", by_f);  // "f025": p(g | f = 0.25) at the grid cells, row-major from (low0, low1)
  std::ofstream out(density_path_, std::ios::app);
  out << line.Str() << "\n";
  if (!out) return Unavailable("cannot append to '" + density_path_ + "'");
  last_density_step_ = trainer_->steps();
  return Status::Ok();
}

void Learner::Report(bool final) {
  const double now = MonotonicSeconds();
  report_.Mark(now);
  const double ups = ups_meter_.Take(trainer_->steps(), now);
  JsonObject m;
  m.Add("elapsed_s", now - start_s_)
      .Add("updates", trainer_->steps())
      .Add("version", params_->published_version())
      .Add("updates_per_s", ups)
      .Add("received", received_)
      .Add("replay_size", replay_->size())
      .Add("eval_skipped", eval_skipped_)
      .Add("invalid", invalid_)
      .Add("train_fraction", train_s_ / std::max(1e-9, now - start_s_));
  JsonObject judge;
  AddOptional(judge, "loss", judge_loss_);
  AddOptional(judge, "accuracy", judge_accuracy_);
  AddOptional(judge, "auc", judge_auc_);
  AddOptional(judge, "mean_logit", judge_logit_);
  m.Add("judge", judge);
  JsonObject loss;
  AddOptional(loss, "validity", validity_);
  AddOptional(loss, "feasibility", feasibility_);
  AddOptional(loss, "coverage", coverage_);
  AddOptional(loss, "desirability", desirability_);
  AddOptional(loss, "entropy_floor", entropy_floor_);
  AddOptional(loss, "support", support_);
  AddOptional(loss, "total", total_);
  m.Add("setter_loss", loss);
  AddOptional(m, "setter_entropy", entropy_);
  m.Add("uniform_entropy", trainer_->uniform_entropy());
  AddOptional(m, "wasserstein", wasserstein_);
  // feasibility_form=blend: the judge's mean success on achieved goals and the group form's weight.
  AddOptional(m, "achieved_feasibility", achieved_feasibility_);
  AddOptional(m, "feasibility_blend", blend_);
  // validity_weighting=inverse_density: the effective sample size of the validity weights (fraction).
  AddOptional(m, "validity_ess", validity_ess_);
  // support_weight > 0: the fraction of the setter's samples outside the region of the
  // remembered achieved goals.
  AddOptional(m, "support_outside", support_outside_);
  m.Add("setter_lag", setter_lag_.Json());
  // Feasibility calibration: mean solver success of setter goals per f bucket of width 0.25
  // ("f025_050": f in [0.25, 0.5)).
  auto calibration_json = [](const FeasibilityCalibration& c) {
    JsonObject o;
    for (int b = 0; b < FeasibilityCalibration::kBuckets; ++b) {
      const auto r = c.success_rate(b);
      o.Add(fmt::format("f{:03d}_{:03d}", 25 * b, 25 * (b + 1)),
            JsonObject().Add("episodes", c.count(b)).Add("success", r ? *r : std::nan("")));
    }
    return o;
  };
  m.Add("calibration", calibration_json(calibration_));
  success_.AddTo(m);
  if (final) m.Add("final", true).Add("calibration_total", calibration_json(calibration_total_));
  std::string calib;
  for (int b = 0; b < FeasibilityCalibration::kBuckets; ++b) {
    const auto r = calibration_.success_rate(b);
    calib += r ? fmt::format(" {:.2f}", *r) : std::string(" -");
  }
  log::Info("step {} ({:.1f}/s) replay {} judge loss {:.3f} auc {:.2f} | setter val {:.2f} feas {:.2f} cov {:.2f} "
            "H {:.2f}/{:.2f} | calib f=.125/.375/.625/.875:{} | lag {:.1f} | success{}",
            trainer_->steps(), ups, replay_->size(), judge_loss_.mean(), judge_auc_.mean(), validity_.mean(),
            feasibility_.mean(), coverage_.mean(), entropy_.mean(), trainer_->uniform_entropy(), calib,
            setter_lag_.mean(), success_.ProgressText());
  rt_->Report(std::move(m));
  success_.Reset();
  calibration_.Reset();
  for (rl::MinMeanMax* s : {&judge_loss_, &judge_accuracy_, &judge_auc_, &judge_logit_, &validity_, &feasibility_,
                            &coverage_, &desirability_, &entropy_floor_, &total_, &entropy_, &wasserstein_,
                            &setter_lag_, &achieved_feasibility_, &blend_, &validity_ess_, &support_,
                            &support_outside_}) {
    s->Reset();
  }
}

Status Learner::Run() {
  SSC_RETURN_IF_ERROR(Publish());  // actors start with the current setter
  start_s_ = MonotonicSeconds();
  report_.Mark(start_s_);
  ups_meter_ = rl::RateMeter(start_s_);
  ups_meter_.Take(trainer_->steps(), start_s_);
  added_at_start_ = replay_->total_added();
  const auto receive = [this](const dds::EpisodeResult& e) { Receive(e); };
  const auto make_ckpt = [this] { return trainer_->MakeCheckpoint(); };
  Status result = Status::Ok();
  while (!process::Runtime::StopRequested() && (max_updates_ == 0 || trainer_->steps() < max_updates_)) {
    // Steps this run may take: setter.replay_ratio per batch_size results received this run.
    const double allowed = replay_ratio_ * static_cast<double>(replay_->total_added() - added_at_start_) /
                           static_cast<double>(batch_size_);
    const bool can_step = replay_->size() >= batch_size_ &&
                          static_cast<double>(trainer_->steps() - steps_at_start_) < allowed;
    Result<int64_t> got = can_step ? episodes_->Drain(receive) : episodes_->WaitAndDrain(0.5, receive);
    if (!got.ok()) {
      if (got.status().code() != StatusCode::kCancelled) result = got.status();
      break;
    }
    if (can_step) {
      const double t0 = MonotonicSeconds();
      const std::vector<SetterExample> batch = replay_->Sample(batch_size_, rng_);
      const SetterStepStats st = trainer_->Step(batch);
      train_s_ += MonotonicSeconds() - t0;
      judge_loss_.Add(st.judge.loss);
      judge_accuracy_.Add(st.judge.accuracy);
      if (st.judge.auc) judge_auc_.Add(*st.judge.auc);
      judge_logit_.Add(st.judge.mean_logit);
      if (st.setter.validity) validity_.Add(*st.setter.validity);
      if (st.setter.feasibility) feasibility_.Add(*st.setter.feasibility);
      if (st.setter.coverage) coverage_.Add(*st.setter.coverage);
      if (st.setter.desirability) desirability_.Add(*st.setter.desirability);
      if (st.setter.entropy_floor) entropy_floor_.Add(*st.setter.entropy_floor);
      if (st.wasserstein) wasserstein_.Add(*st.wasserstein);
      if (st.setter.achieved_feasibility) achieved_feasibility_.Add(*st.setter.achieved_feasibility);
      if (st.setter.blend) blend_.Add(*st.setter.blend);
      if (st.setter.validity_ess) validity_ess_.Add(*st.setter.validity_ess);
      if (st.setter.support) support_.Add(*st.setter.support);
      if (st.setter.support_outside) support_outside_.Add(*st.setter.support_outside);
      total_.Add(st.setter.total);
      entropy_.Add(st.setter.entropy);
      if (!std::isfinite(st.setter.total) || !std::isfinite(st.judge.loss)) {
        result = Internal("non-finite setter or judge loss at step " + std::to_string(trainer_->steps()));
        break;
      }
      if (trainer_->steps() % publish_every_ == 0) {
        if (Status s = Publish(); !s.ok()) log::Warn("publishing setter parameters: {}", s.message());
      }
      if (density_every_ > 0 && trainer_->steps() % density_every_ == 0) SSC_RETURN_IF_ERROR(WriteDensity());
      SSC_RETURN_IF_ERROR(ckpt_->MaybeSave(trainer_->steps(), make_ckpt));
    }
    if (report_.Due(MonotonicSeconds())) Report(false);
  }
  (void)episodes_->Drain(receive);
  if (params_->published_version() != trainer_->steps()) (void)Publish();
  // The final snapshot, unless this step has one already or this run took no step (a resumed
  // run's first step would then repeat the previous run's last, which reads as a new run).
  if (density_every_ > 0 && trainer_->steps() > std::max(last_density_step_, steps_at_start_))
    SSC_RETURN_IF_ERROR(WriteDensity());
  Report(true);
  SSC_RETURN_IF_ERROR(ckpt_->Save(trainer_->steps(), trainer_->MakeCheckpoint(),
                                  process::Runtime::StopRequested() ? "shutdown" : "end"));
  params_->WaitForAcks(1.0);
  log::Info("setter_learner stopping at step {} ({} this run)", trainer_->steps(), trainer_->steps() - steps_at_start_);
  return result;
}

}  // namespace

Status RunSetterLearner(const Config& cfg, const LearnerFlags& flags) {
  return process::RunRole(std::make_unique<Learner>(cfg, flags), "setter_learner DDS teardown");
}

}  // namespace ssc::setter
