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

class SetterLearner : public process::Learner {
 public:
  SetterLearner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run() { return process::LearnerLoop(*this, LoopOptions(), *params_, *rt_, *ckpt_).Run(); }

  int64_t steps() const override { return trainer_->steps(); }
  Result<process::Fetched> Fetch(Meters& meters) override;
  process::StepStats Step() override;
  process::ParamsView Params() override {
    blob_ = trainer_->PublishBlob();
    return {blob_, trainer_->publish_layout_hash()};
  }
  nn::Checkpoint MakeCheckpoint() const override;
  std::string Report(const process::ReportInfo& info, JsonObject& record) override;
  Status AfterStep() override;
  Status Finish(Meters& meters) override;

 private:
  process::LearnerLoopOptions LoopOptions() const;
  void Receive(const dds::EpisodeResult& e, Meters& meters);
  Status WriteDensity();

  const Config& cfg_;
  LearnerFlags flags_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  std::unique_ptr<SetterTrainer> trainer_;
  std::optional<SetterReplay> replay_;
  std::optional<process::Checkpointer> ckpt_;
  std::optional<process::ParamPublisher> params_;
  std::optional<process::EpisodeResultStream> episodes_;
  Rng rng_;
  int batch_size_ = 0, density_grid_ = 32;
  int64_t density_every_ = 0;
  int64_t last_density_step_ = -1;  // step of this run's newest snapshot
  double replay_ratio_ = 1.0;
  bool keep_observation_ = false;
  int64_t steps_at_start_ = 0, added_at_start_ = 0, frames_at_start_ = 0;
  std::optional<RateMeter> frames_meter_;  // frames_ per second, from the loop's start (the first report)
  std::optional<SetterExample> last_example_;  // conditions the density snapshots
  std::string density_path_;
  std::vector<float> blob_;  // the published parameters (Params)

  process::SuccessBySource success_;  // since the last report
  FeasibilityCalibration calibration_, calibration_total_;
  // Env steps of the non-eval episodes received (continues across --resume), the solver's
  // x axis ("frames") for the setter's curves.
  int64_t frames_ = 0;
  int64_t received_ = 0, eval_skipped_ = 0, invalid_ = 0, without_setter_ = 0;
};

// The checkpoint counter of frames_ (a checkpoint from before it had none: 0).
constexpr char kFramesCounter[] = "received_frames";

Status SetterLearner::Init() {
  density_every_ = cfg_.Int("setter.density_every_updates");
  density_grid_ = static_cast<int>(cfg_.Int("setter.density_grid"));

  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::StartSingle(cfg_, "setter_learner"));
  nn::SetNumThreads(static_cast<int>(cfg_.Int("learner.threads")));
  SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg_.Str("env.name"), cfg_.Map("env.params")));
  const models::SetterEnvSpec setter_spec = models::SetterEnvSpec::Of(spec);
  SSC_ASSIGN_OR_RETURN(trainer_, SetterTrainer::Create(cfg_, setter_spec, rt_->Seed(0x5E77E4)));
  rng_.Seed(rt_->Seed(0x5E77E5, /*per_run=*/true));
  const SetterOptions& o = trainer_->options();
  batch_size_ = o.batch_size;
  replay_ratio_ = o.replay_ratio;
  replay_.emplace(o.replay_capacity, trainer_->batch_shape());
  keep_observation_ = trainer_->net_config().conditioning == models::SetterConditioningKind::kResnet;

  ckpt_.emplace(rt_->run_dir(), "setter", static_cast<int>(cfg_.Int("setter.keep_checkpoints")),
                cfg_.Float("setter.checkpoint_interval_s"), /*every_updates=*/0);
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    if (auto it = ckpt->counters.find(kFramesCounter); it != ckpt->counters.end()) frames_ = it->second;
    log::Info("resumed from checkpoint: step {}", trainer_->steps());
  }
  steps_at_start_ = trainer_->steps();
  frames_at_start_ = frames_;
  added_at_start_ = replay_->total_added();
  density_path_ = rt_->run_dir().path() + "/setter_density.jsonl";

  SSC_ASSIGN_OR_RETURN(auto pw, process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSetter,
                                                                trainer_->net_config().ParamsModel()));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(*rt_, process::EpisodeShapeOf(spec)));
  episodes_.emplace(std::move(er));
  log::Info("setter_learner run {:016x}: {} (goal dim {}), conditioning {}, batch {}, replay {}, {} setter parameters",
            rt_->run_id(), spec.name, spec.goal.dim, models::SetterConditioningName(trainer_->net_config().conditioning),
            batch_size_, o.replay_capacity, trainer_->PublishBlob().size());
  return Status::Ok();
}

void SetterLearner::Receive(const dds::EpisodeResult& e, Meters& meters) {
  ++received_;
  success_.Add(e.goal_source, e.reward, e.reward > 0.5f);
  // Eval episodes measure the solver; they never train the judge or the setter.
  if (e.goal_source == dds::kGoalEval) {
    ++eval_skipped_;
    return;
  }
  frames_ += e.episode_length;
  if (e.goal_source == dds::kGoalSetter) {
    calibration_.Add(e.feasibility, e.reward > 0.5f);
    calibration_total_.Add(e.feasibility, e.reward > 0.5f);
    if (e.setter_version >= 0) meters.Add("setter_lag", static_cast<double>(trainer_->steps() - e.setter_version));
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

process::LearnerLoopOptions SetterLearner::LoopOptions() const {
  process::LearnerLoopOptions o{.role = "setter_learner",
                                .step_noun = "step",
                                .loss_noun = "setter or judge loss",
                                .params_noun = "setter parameters",
                                .max_steps = cfg_.Int("setter.max_updates"),
                                .publish_every = cfg_.Int("setter.publish_every"),
                                .report_interval_s = cfg_.Float("metrics.report_interval_s"),
                                // A loss that is off, or had no sample, reports null.
                                .meters = Meters(Meters::Empty::kNull)};
  // The progress line's figures are listed from the start (null until they exist); every other
  // stat the trainer's terms report (setter_trainer.h) joins the record when it first appears.
  for (const char* name : {"judge.loss", "judge.accuracy", "judge.auc", "judge.mean_logit", "setter_loss.validity",
                           "setter_loss.feasibility", "setter_loss.coverage", "setter_loss.total", "setter_entropy"}) {
    o.meters.Declare(name);
  }
  o.meters.Declare("setter_lag", Meters::Show::kMinMeanMax);
  return o;
}

Result<process::Fetched> SetterLearner::Fetch(Meters& meters) {
  // Steps this run may take: setter.replay_ratio per batch_size results received this run.
  const double allowed = replay_ratio_ * static_cast<double>(replay_->total_added() - added_at_start_) /
                         static_cast<double>(batch_size_);
  const bool can_step =
      replay_->size() >= batch_size_ && static_cast<double>(trainer_->steps() - steps_at_start_) < allowed;
  const auto receive = [&](const dds::EpisodeResult& e) { Receive(e, meters); };
  Result<int64_t> got = can_step ? episodes_->Drain(receive) : episodes_->WaitAndDrain(0.5, receive);
  if (!got.ok()) return got.status();
  return can_step ? process::Fetched::kReady : process::Fetched::kNotYet;
}

process::StepStats SetterLearner::Step() {
  StepStats st = trainer_->Step(replay_->Sample(batch_size_, rng_));
  // Finite exactly when both losses are (a step with no setter term enabled has no total).
  const double loss = st.scalars.Find("setter_loss.total").value_or(0.0) + st.scalars.Find("judge.loss").value_or(0.0);
  return {.loss = loss, .scalars = std::move(st.scalars)};
}

nn::Checkpoint SetterLearner::MakeCheckpoint() const {
  nn::Checkpoint ckpt = trainer_->MakeCheckpoint();
  ckpt.counters[kFramesCounter] = frames_;
  return ckpt;
}

Status SetterLearner::AfterStep() {
  if (density_every_ > 0 && trainer_->steps() % density_every_ == 0) return WriteDensity();
  return Status::Ok();
}

Status SetterLearner::Finish(Meters& meters) {
  (void)episodes_->Drain([&](const dds::EpisodeResult& e) { Receive(e, meters); });
  // The final snapshot, unless this step has one already or this run took no step (a resumed
  // run's first step would then repeat the previous run's last, which reads as a new run).
  if (density_every_ > 0 && trainer_->steps() > std::max(last_density_step_, steps_at_start_)) return WriteDensity();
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

std::string SetterLearner::Report(const process::ReportInfo& info, JsonObject& record) {
  record.Add("received", received_)
      .Add("frames", frames_)
      .Add("replay_size", replay_->size())
      .Add("eval_skipped", eval_skipped_)
      .Add("invalid", invalid_)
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
  success_.AddTo(record);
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
      m.Mean("setter_entropy"), trainer_->uniform_entropy(), calib, m.Mean("setter_lag"), success_.ProgressText());
  // The monitor's row: frames of the episodes received, the replay as the queue, the judge and
  // the calibration as the headline (a figure without samples this report keeps its last value).
  if (!frames_meter_) frames_meter_.emplace(info.start_s).Take(frames_at_start_, info.start_s);
  const MinMeanMax& lag = m.Get("setter_lag");
  process::Vitals vitals{.frames_per_s = frames_meter_->Take(frames_, info.now),
                         .version = params_->published_version(),
                         .lag = lag.count() > 0 ? std::optional<double>(lag.mean()) : std::nullopt,
                         .queue = replay_->size(),
                         .rejected = {{"unusable_episode", invalid_}}};
  if (m.Get("judge.loss").count() > 0) vitals.Headline("judge_loss", m.Mean("judge.loss"));
  if (m.Get("judge.auc").count() > 0) vitals.Headline("judge_auc", m.Mean("judge.auc"));
  std::vector<std::optional<double>> by_f;
  for (int b = 0; b < FeasibilityCalibration::kBuckets; ++b) by_f.push_back(calibration_.success_rate(b));
  if (std::any_of(by_f.begin(), by_f.end(), [](const auto& r) { return r.has_value(); })) vitals.Headline("calibration", by_f);
  rt_->SetVitals(vitals);
  success_.Reset();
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
