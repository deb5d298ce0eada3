#include "setter_learner/learner.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/meters.h"
#include "common/base/rng.h"
#include "common/dds/dds.h"
#include "common/nn/nn.h"
#include "common/process/learner_loop.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "setter_learner/goal_gan_learner.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_metrics.h"
#include "setter_learner/setter_role.h"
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

class SetterLearner : public SetterRole {
 public:
  SetterLearner(const Config& cfg, const LearnerFlags& flags) : SetterRole(cfg, flags, dds::kGoalSetter) {}

  int64_t steps() const override { return trainer_->steps(); }
  process::StepStats Step() override;
  process::ParamsView Params() override {
    blob_ = trainer_->PublishBlob();
    return {blob_, trainer_->publish_layout_hash()};
  }
  Status AfterStep() override;

 private:
  Result<std::string> CreateTrainer(const env::EnvSpec& spec) override;
  Status RestoreTrainer(const nn::Checkpoint& ckpt) override { return trainer_->Restore(ckpt); }
  void LogStart(const env::EnvSpec& spec) const override;
  void DescribeLoop(process::LearnerLoopOptions& options) const override;
  bool BatchReady() const override { return replay_->size() >= batch_size_; }
  double StepsAllowed() const override;
  void Take(const dds::EpisodeResult& e) override;
  nn::Checkpoint TrainerCheckpoint() const override { return trainer_->MakeCheckpoint(); }
  std::string ReportRole(const process::ReportInfo& info, JsonObject& record, process::Vitals& vitals) override;
  Status AfterFinalDrain() override;
  Status WriteDensity();

  std::unique_ptr<SetterTrainer> trainer_;
  std::optional<SetterReplay> replay_;
  Rng rng_;
  int batch_size_ = 0, density_grid_ = 32;
  int64_t density_every_ = 0;
  int64_t last_density_step_ = -1;  // step of this run's newest snapshot
  double replay_ratio_ = 1.0;
  bool keep_observation_ = false;
  int64_t added_at_start_ = 0;
  std::optional<SetterExample> last_example_;  // conditions the density snapshots
  std::string density_path_;
  std::vector<float> blob_;  // the published parameters (Params)

  FeasibilityCalibration calibration_, calibration_total_;  // calibration_: since the last report
  int64_t invalid_ = 0, without_setter_ = 0;
};

Result<std::string> SetterLearner::CreateTrainer(const env::EnvSpec& spec) {
  density_every_ = cfg().Int("setter.density_every_updates");
  density_grid_ = static_cast<int>(cfg().Int("setter.density_grid"));
  const models::SetterEnvSpec setter_spec = models::SetterEnvSpec::Of(spec);
  SSC_ASSIGN_OR_RETURN(trainer_, SetterTrainer::Create(cfg(), setter_spec, runtime().Seed(0x5E77E4)));
  rng_.Seed(runtime().Seed(0x5E77E5, /*per_run=*/true));
  const SetterOptions& o = trainer_->options();
  batch_size_ = o.batch_size;
  replay_ratio_ = o.replay_ratio;
  replay_.emplace(o.replay_capacity, trainer_->batch_shape());
  added_at_start_ = replay_->total_added();
  keep_observation_ = trainer_->net_config().conditioning == models::SetterConditioningKind::kResnet;
  density_path_ = runtime().run_dir().path() + "/setter_density.jsonl";
  return trainer_->net_config().ParamsModel();
}

void SetterLearner::LogStart(const env::EnvSpec& spec) const {
  log::Info("setter_learner run {:016x}: {} (goal dim {}), conditioning {}, batch {}, replay {}, {} setter parameters",
            runtime().run_id(), spec.name, spec.goal.dim,
            models::SetterConditioningName(trainer_->net_config().conditioning), batch_size_,
            trainer_->options().replay_capacity, trainer_->PublishBlob().size());
}

void SetterLearner::Take(const dds::EpisodeResult& e) {
  if (e.goal_source == dds::kGoalSetter) {
    calibration_.Add(e.feasibility, e.reward > 0.5f);
    calibration_total_.Add(e.feasibility, e.reward > 0.5f);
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

void SetterLearner::DescribeLoop(process::LearnerLoopOptions& o) const {
  o.loss_noun = "setter or judge loss";
  o.params_noun = "setter parameters";
  // The progress line's figures are listed from the start (null until they exist); every other
  // stat the trainer's terms report (setter_trainer.h) joins the record when it first appears.
  for (const char* name : {"judge.loss", "judge.accuracy", "judge.auc", "judge.mean_logit", "setter_loss.validity",
                           "setter_loss.feasibility", "setter_loss.coverage", "setter_loss.total", "setter_entropy"}) {
    o.meters.Declare(name);
  }
}

double SetterLearner::StepsAllowed() const {
  // setter.replay_ratio per batch_size results received this run.
  return replay_ratio_ * static_cast<double>(replay_->total_added() - added_at_start_) /
         static_cast<double>(batch_size_);
}

process::StepStats SetterLearner::Step() {
  StepStats st = trainer_->Step(replay_->Sample(batch_size_, rng_));
  // Finite exactly when both losses are (a step with no setter term enabled has no total).
  const double loss = st.scalars.Find("setter_loss.total").value_or(0.0) + st.scalars.Find("judge.loss").value_or(0.0);
  return {.loss = loss, .scalars = std::move(st.scalars)};
}

Status SetterLearner::AfterStep() {
  if (density_every_ > 0 && trainer_->steps() % density_every_ == 0) return WriteDensity();
  return Status::Ok();
}

Status SetterLearner::AfterFinalDrain() {
  // The final snapshot, unless this step has one already or this run took no step (a resumed
  // run's first step would then repeat the previous run's last, which reads as a new run).
  if (density_every_ > 0 && trainer_->steps() > std::max(last_density_step_, steps_at_start())) return WriteDensity();
  return Status::Ok();
}

Status SetterLearner::WriteDensity() {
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

std::string SetterLearner::ReportRole(const process::ReportInfo& info, JsonObject& record, process::Vitals& vitals) {
  record.Add("replay_size", replay_->size())
      .Add("eval_skipped", eval_skipped())
      .Add("invalid", invalid_)
      // Episodes of other goal sources (uniform, oracle, eval ...): they train the judge too.
      .Add("non_setter_episodes", without_setter_)
      .Add("uniform_entropy", trainer_->uniform_entropy());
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
  record.Add("calibration", calibration_json(calibration_));
  success().AddTo(record);
  if (info.final) record.Add("calibration_total", calibration_json(calibration_total_));
  std::string calib;
  for (int b = 0; b < FeasibilityCalibration::kBuckets; ++b) {
    const auto r = calibration_.success_rate(b);
    calib += r ? fmt::format(" {:.2f}", *r) : std::string(" -");
  }
  const Meters& m = info.meters;
  std::string line = fmt::format(
      "step {} ({:.1f}/s) replay {} judge loss {:.3f} auc {:.2f} | setter val {:.2f} feas {:.2f} cov {:.2f} "
      "H {:.2f}/{:.2f} | calib f=.125/.375/.625/.875:{} | lag {:.1f} | success{}",
      info.steps, info.steps_per_s, replay_->size(), m.Mean("judge.loss"), m.Mean("judge.auc"),
      m.Mean("setter_loss.validity"), m.Mean("setter_loss.feasibility"), m.Mean("setter_loss.coverage"),
      m.Mean("setter_entropy"), trainer_->uniform_entropy(), calib, m.Mean("setter_lag"), success().ProgressText());
  // The monitor's row: the replay as the queue, the judge and the calibration as the headline
  // (a figure without samples this report keeps its last value).
  vitals.queue = replay_->size();
  vitals.rejected = {{"unusable_episode", invalid_}};
  if (m.Get("judge.loss").count() > 0) vitals.Headline("judge_loss", m.Mean("judge.loss"));
  if (m.Get("judge.auc").count() > 0) vitals.Headline("judge_auc", m.Mean("judge.auc"));
  std::vector<std::optional<double>> by_f;
  for (int b = 0; b < FeasibilityCalibration::kBuckets; ++b) by_f.push_back(calibration_.success_rate(b));
  if (std::any_of(by_f.begin(), by_f.end(), [](const auto& r) { return r.has_value(); })) vitals.Headline("calibration", by_f);
  calibration_.Reset();
  return line;
}

}  // namespace

Status RunSetterLearner(const Config& cfg, const LearnerFlags& flags) {
  // The Goal GAN's learner labels only goals its own goal source repeated, and that source
  // loads only the Goal GAN's generator: one without the other trains on nothing.
  const bool gan = cfg.Str("setter.algorithm") == "goal_gan";
  if (gan != (cfg.Str("actor.goal_source") == "goal_gan"))
    return InvalidArgument("setter.algorithm '" + cfg.Str("setter.algorithm") + "' with actor.goal_source '" +
                           cfg.Str("actor.goal_source") + "': the Goal GAN (goal_gan) needs both set to goal_gan");
  if (gan) return RunGoalGanLearner(cfg, flags);
  return process::RunRole(std::make_unique<SetterLearner>(cfg, flags), "setter_learner DDS teardown");
}

}  // namespace ssc::setter
