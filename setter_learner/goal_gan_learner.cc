#include "setter_learner/goal_gan_learner.h"

#include <cmath>
#include <deque>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/meters.h"
#include "common/base/rng.h"
#include "common/dds/dds.h"
#include "common/models/setter_models.h"
#include "common/nn/nn.h"
#include "common/process/learner_loop.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "setter_learner/goal_gan_trainer.h"

namespace ssc::setter {
namespace {

// The checkpoint counter of frames_ (as the setter's).
constexpr char kFramesCounter[] = "received_frames";

class GoalGanLearner : public process::Learner {
 public:
  GoalGanLearner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run() { return process::LearnerLoop(*this, LoopOptions(), *params_, *rt_, *ckpt_).Run(); }

  int64_t steps() const override { return trainer_->steps(); }
  Result<process::Fetched> Fetch(Meters& meters) override;
  process::StepStats Step() override;
  process::ParamsView Params() override { return {trainer_->PublishBlob(), trainer_->publish_layout_hash()}; }
  nn::Checkpoint MakeCheckpoint() const override {
    nn::Checkpoint ckpt = trainer_->MakeCheckpoint();
    ckpt.counters[kFramesCounter] = frames_;
    return ckpt;
  }
  std::string Report(const process::ReportInfo& info, JsonObject& record) override;
  Status Finish(Meters& meters) override {
    (void)episodes_->Drain([&](const dds::EpisodeResult& e) { Receive(e, meters); });
    return Status::Ok();
  }

 private:
  process::LearnerLoopOptions LoopOptions() const;
  void Receive(const dds::EpisodeResult& e, Meters& meters);

  const Config& cfg_;
  LearnerFlags flags_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  std::unique_ptr<GoalGanTrainer> trainer_;
  std::optional<GoalLabeler> labeler_;
  std::optional<process::Checkpointer> ckpt_;
  std::optional<process::ParamPublisher> params_;
  std::optional<process::EpisodeResultStream> episodes_;
  Rng rng_;
  std::deque<LabelledGoal> labels_;  // the newest goal_gan.label_capacity
  std::vector<LabelledGoal> batch_;
  int64_t steps_at_start_ = 0, labelled_this_run_ = 0, frames_at_start_ = 0;
  std::optional<RateMeter> frames_meter_;
  process::SuccessBySource success_;  // since the last report
  int64_t labelled_report_ = 0, intermediate_report_ = 0;  // since the last report
  int64_t frames_ = 0;  // env steps of the non-eval episodes received (continues across --resume)
  int64_t received_ = 0, eval_skipped_ = 0, other_source_ = 0;
};

Status GoalGanLearner::Init() {
  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::StartSingle(cfg_, "setter_learner"));
  nn::SetNumThreads(static_cast<int>(cfg_.Int("learner.threads")));
  SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg_.Str("env.name"), cfg_.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(const models::GoalGanConfig config,
                       models::GoalGanConfig::FromConfig(cfg_, spec.goal.low, spec.goal.high));
  SSC_ASSIGN_OR_RETURN(const GoalGanOptions options, GoalGanOptions::FromConfig(cfg_));
  SSC_ASSIGN_OR_RETURN(const models::GoalGanLabelOptions label_options, models::GoalGanLabelOptions::FromConfig(cfg_));
  trainer_ = std::make_unique<GoalGanTrainer>(config, options, rt_->Seed(0x60A16B));
  labeler_.emplace(label_options, options.max_pending);
  rng_.Seed(rt_->Seed(0x60A16C, /*per_run=*/true));

  ckpt_.emplace(rt_->run_dir(), "setter", static_cast<int>(cfg_.Int("setter.keep_checkpoints")),
                cfg_.Float("setter.checkpoint_interval_s"), /*every_updates=*/0);
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    if (auto it = ckpt->counters.find(kFramesCounter); it != ckpt->counters.end()) frames_ = it->second;
    log::Info("resumed from checkpoint: step {}", trainer_->steps());
  } else if (options.pretrain_steps > 0) {
    // The actors' first goals come from this generator: spread over the box, not wherever a
    // random initialisation squashes them (Florensa et al.'s pretrain_uniform).
    trainer_->PretrainUniform(options.pretrain_steps);
    log::Info("Goal GAN pretrained towards uniform goals over the box: {} steps", options.pretrain_steps);
  }
  steps_at_start_ = trainer_->steps();
  frames_at_start_ = frames_;

  SSC_ASSIGN_OR_RETURN(auto pw, process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSetter, config.ParamsModel()));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(*rt_, process::EpisodeShapeOf(spec)));
  episodes_.emplace(std::move(er));
  log::Info("setter_learner run {:016x}: Goal GAN on {} (goal dim {}), {} attempts per goal, intermediate iff {} < "
            "success rate < {}, batch {}, {} labelled goals kept, {} generator parameters",
            rt_->run_id(), spec.name, spec.goal.dim, label_options.attempts, label_options.r_min, label_options.r_max,
            options.batch_size, options.label_capacity, trainer_->PublishBlob().size());
  return Status::Ok();
}

void GoalGanLearner::Receive(const dds::EpisodeResult& e, Meters& meters) {
  ++received_;
  success_.Add(e.goal_source, e.reward, e.reward > 0.5f);
  if (e.goal_source == dds::kGoalEval) {
    ++eval_skipped_;
    return;
  }
  frames_ += e.episode_length;
  // Only the Goal GAN's goals carry the id their attempts are labelled by.
  if (e.goal_source != dds::kGoalGan) {
    if (other_source_++ == 0)
      log::Warn("dropping episode results of goal source '{}': the Goal GAN labels goal_gan goals only",
                dds::GoalSourceName(e.goal_source));
    return;
  }
  if (e.setter_version >= 0) meters.Add("setter_lag", static_cast<double>(trainer_->steps() - e.setter_version));
  std::optional<LabelledGoal> label =
      labeler_->Add(e.actor_id, e.run_id, e.goal_id, dds::AsSpan(e.goal), e.reward > 0.5f);
  if (!label) return;
  ++labelled_this_run_;
  ++labelled_report_;
  intermediate_report_ += label->intermediate ? 1 : 0;
  labels_.push_back(std::move(*label));
  if (static_cast<int>(labels_.size()) > trainer_->options().label_capacity) labels_.pop_front();
}

process::LearnerLoopOptions GoalGanLearner::LoopOptions() const {
  process::LearnerLoopOptions o{.role = "setter_learner",
                                .step_noun = "step",
                                .loss_noun = "Goal GAN loss",
                                .params_noun = "Goal GAN generator parameters",
                                .max_steps = cfg_.Int("setter.max_updates"),
                                .publish_every = cfg_.Int("setter.publish_every"),
                                .report_interval_s = cfg_.Float("metrics.report_interval_s"),
                                .meters = Meters(Meters::Empty::kNull)};
  for (const char* name : {"gan.d_loss", "gan.g_loss", "gan.d_labelled", "gan.d_generated", "gan.intermediate_fraction"})
    o.meters.Declare(name);
  o.meters.Declare("setter_lag", Meters::Show::kMinMeanMax);
  return o;
}

Result<process::Fetched> GoalGanLearner::Fetch(Meters& meters) {
  // Steps this run may take: goal_gan.replay_ratio per goal labelled this run.
  const double allowed = trainer_->options().replay_ratio * static_cast<double>(labelled_this_run_);
  const bool can_step = static_cast<int>(labels_.size()) >= trainer_->options().batch_size &&
                        static_cast<double>(trainer_->steps() - steps_at_start_) < allowed;
  const auto receive = [&](const dds::EpisodeResult& e) { Receive(e, meters); };
  Result<int64_t> got = can_step ? episodes_->Drain(receive) : episodes_->WaitAndDrain(0.5, receive);
  if (!got.ok()) return got.status();
  return can_step ? process::Fetched::kReady : process::Fetched::kNotYet;
}

process::StepStats GoalGanLearner::Step() {
  batch_.clear();
  const int n = trainer_->options().batch_size;
  for (int i = 0; i < n; ++i) batch_.push_back(labels_[rng_.UniformInt(labels_.size())]);
  NamedScalars st = trainer_->Step(batch_);
  const double loss = st.Find("gan.d_loss").value_or(0.0) + st.Find("gan.g_loss").value_or(0.0);
  return {.loss = loss, .scalars = std::move(st)};
}

std::string GoalGanLearner::Report(const process::ReportInfo& info, JsonObject& record) {
  const double intermediate =
      labelled_report_ > 0 ? static_cast<double>(intermediate_report_) / static_cast<double>(labelled_report_) : std::nan("");
  record.Add("received", received_)
      .Add("frames", frames_)
      .Add("eval_skipped", eval_skipped_)
      .Add("other_source", other_source_)
      .Add("goal_gan", JsonObject()
                           .Add("labelled", labeler_->labelled())
                           .Add("intermediate", labeler_->intermediate())
                           .Add("labelled_report", labelled_report_)
                           .Add("intermediate_fraction", intermediate)
                           .Add("pending", labeler_->pending())
                           .Add("dropped", labeler_->dropped())
                           .Add("kept", static_cast<int64_t>(labels_.size())));
  success_.AddTo(record);
  const Meters& m = info.meters;
  std::string line = fmt::format(
      "step {} ({:.1f}/s) labelled {} (+{}, intermediate {:.2f}) kept {} pending {} | D loss {:.3f} G loss {:.3f} "
      "D(labelled) {:.2f} D(generated) {:.2f} | lag {:.1f} | success{}",
      info.steps, info.steps_per_s, labeler_->labelled(), labelled_report_, intermediate, labels_.size(),
      labeler_->pending(), m.Mean("gan.d_loss"), m.Mean("gan.g_loss"), m.Mean("gan.d_labelled"),
      m.Mean("gan.d_generated"), m.Mean("setter_lag"), success_.ProgressText());
  if (!frames_meter_) frames_meter_.emplace(info.start_s).Take(frames_at_start_, info.start_s);
  const MinMeanMax& lag = m.Get("setter_lag");
  process::Vitals vitals{.frames_per_s = frames_meter_->Take(frames_, info.now),
                         .version = params_->published_version(),
                         .lag = lag.count() > 0 ? std::optional<double>(lag.mean()) : std::nullopt,
                         .queue = static_cast<int64_t>(labels_.size()),
                         .rejected = {{"other_source", other_source_}, {"dropped_pending", labeler_->dropped()}}};
  if (labelled_report_ > 0) vitals.Headline("intermediate", intermediate);
  if (m.Get("gan.d_loss").count() > 0) vitals.Headline("d_loss", m.Mean("gan.d_loss"));
  rt_->SetVitals(vitals);
  success_.Reset();
  labelled_report_ = intermediate_report_ = 0;
  return line;
}

}  // namespace

Status RunGoalGanLearner(const Config& cfg, const LearnerFlags& flags) {
  return process::RunRole(std::make_unique<GoalGanLearner>(cfg, flags), "setter_learner DDS teardown");
}

}  // namespace ssc::setter
