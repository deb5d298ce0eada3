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
#include "setter_learner/setter_role.h"

namespace ssc::setter {
namespace {

class GoalGanLearner : public SetterRole {
 public:
  GoalGanLearner(const Config& cfg, const LearnerFlags& flags) : SetterRole(cfg, flags, dds::kGoalGan) {}

  int64_t steps() const override { return trainer_->steps(); }
  process::StepStats Step() override;
  process::ParamsView Params() override { return {trainer_->PublishBlob(), trainer_->publish_layout_hash()}; }

 private:
  Result<std::string> CreateTrainer(const env::EnvSpec& spec) override;
  Status RestoreTrainer(const nn::Checkpoint& ckpt) override { return trainer_->Restore(ckpt); }
  void StartFresh() override;
  void LogStart(const env::EnvSpec& spec) const override;
  void DescribeLoop(process::LearnerLoopOptions& options) const override;
  bool BatchReady() const override {
    return static_cast<int>(labels_.size()) >= trainer_->options().batch_size;
  }
  // goal_gan.replay_ratio per goal labelled this run.
  double StepsAllowed() const override {
    return trainer_->options().replay_ratio * static_cast<double>(labelled_this_run_);
  }
  void Take(const dds::EpisodeResult& e) override;
  nn::Checkpoint TrainerCheckpoint() const override { return trainer_->MakeCheckpoint(); }
  std::string ReportRole(const process::ReportInfo& info, JsonObject& record, process::Vitals& vitals) override;

  std::unique_ptr<GoalGanTrainer> trainer_;
  std::optional<GoalLabeler> labeler_;
  models::GoalGanLabelOptions label_options_;
  Rng rng_;
  std::deque<LabelledGoal> labels_;  // the newest goal_gan.label_capacity
  std::vector<LabelledGoal> batch_;
  int64_t labelled_this_run_ = 0;
  int64_t labelled_report_ = 0, intermediate_report_ = 0;  // since the last report
  int64_t other_source_ = 0;
};

Result<std::string> GoalGanLearner::CreateTrainer(const env::EnvSpec& spec) {
  SSC_ASSIGN_OR_RETURN(const models::GoalGanConfig config,
                       models::GoalGanConfig::FromConfig(cfg(), spec.goal.low, spec.goal.high));
  SSC_ASSIGN_OR_RETURN(const GoalGanOptions options, GoalGanOptions::FromConfig(cfg()));
  SSC_ASSIGN_OR_RETURN(label_options_, models::GoalGanLabelOptions::FromConfig(cfg()));
  trainer_ = std::make_unique<GoalGanTrainer>(config, options, runtime().Seed(0x60A16B));
  labeler_.emplace(label_options_, options.max_pending);
  rng_.Seed(runtime().Seed(0x60A16C, /*per_run=*/true));
  return config.ParamsModel();
}

void GoalGanLearner::StartFresh() {
  const int steps = trainer_->options().pretrain_steps;
  if (steps <= 0) return;
  // The actors' first goals come from this generator: spread over the box, not wherever a
  // random initialisation squashes them (Florensa et al.'s pretrain_uniform).
  trainer_->PretrainUniform(steps);
  log::Info("Goal GAN pretrained towards uniform goals over the box: {} steps", steps);
}

void GoalGanLearner::LogStart(const env::EnvSpec& spec) const {
  const GoalGanOptions& options = trainer_->options();
  log::Info("setter_learner run {:016x}: Goal GAN on {} (goal dim {}), {} attempts per goal, intermediate iff {} < "
            "success rate < {}, batch {}, {} labelled goals kept, {} generator parameters",
            runtime().run_id(), spec.name, spec.goal.dim, label_options_.attempts, label_options_.r_min,
            label_options_.r_max, options.batch_size, options.label_capacity, trainer_->PublishBlob().size());
}

void GoalGanLearner::Take(const dds::EpisodeResult& e) {
  // Only the Goal GAN's goals carry the id their attempts are labelled by.
  if (e.goal_source != dds::kGoalGan) {
    if (other_source_++ == 0)
      log::Warn("dropping episode results of goal source '{}': the Goal GAN labels goal_gan goals only",
                dds::GoalSourceName(e.goal_source));
    return;
  }
  std::optional<LabelledGoal> label =
      labeler_->Add(e.actor_id, e.run_id, e.goal_id, dds::AsSpan(e.goal), e.reward > 0.5f);
  if (!label) return;
  ++labelled_this_run_;
  ++labelled_report_;
  intermediate_report_ += label->intermediate ? 1 : 0;
  labels_.push_back(std::move(*label));
  if (static_cast<int>(labels_.size()) > trainer_->options().label_capacity) labels_.pop_front();
}

void GoalGanLearner::DescribeLoop(process::LearnerLoopOptions& o) const {
  o.loss_noun = "Goal GAN loss";
  o.params_noun = "Goal GAN generator parameters";
  for (const char* name : {"gan.d_loss", "gan.g_loss", "gan.d_labelled", "gan.d_generated", "gan.intermediate_fraction"})
    o.meters.Declare(name);
}

process::StepStats GoalGanLearner::Step() {
  batch_.clear();
  const int n = trainer_->options().batch_size;
  for (int i = 0; i < n; ++i) batch_.push_back(labels_[rng_.UniformInt(labels_.size())]);
  NamedScalars st = trainer_->Step(batch_);
  const double loss = st.Find("gan.d_loss").value_or(0.0) + st.Find("gan.g_loss").value_or(0.0);
  return {.loss = loss, .scalars = std::move(st)};
}

std::string GoalGanLearner::ReportRole(const process::ReportInfo& info, JsonObject& record, process::Vitals& vitals) {
  const double intermediate =
      labelled_report_ > 0 ? static_cast<double>(intermediate_report_) / static_cast<double>(labelled_report_) : std::nan("");
  record.Add("eval_skipped", eval_skipped())
      .Add("other_source", other_source_)
      .Add("goal_gan", JsonObject()
                           .Add("labelled", labeler_->labelled())
                           .Add("intermediate", labeler_->intermediate())
                           .Add("labelled_report", labelled_report_)
                           .Add("intermediate_fraction", intermediate)
                           .Add("pending", labeler_->pending())
                           .Add("dropped", labeler_->dropped())
                           .Add("kept", static_cast<int64_t>(labels_.size())));
  success().AddTo(record);
  const Meters& m = info.meters;
  std::string line = fmt::format(
      "step {} ({:.1f}/s) labelled {} (+{}, intermediate {:.2f}) kept {} pending {} | D loss {:.3f} G loss {:.3f} "
      "D(labelled) {:.2f} D(generated) {:.2f} | lag {:.1f} | success{}",
      info.steps, info.steps_per_s, labeler_->labelled(), labelled_report_, intermediate, labels_.size(),
      labeler_->pending(), m.Mean("gan.d_loss"), m.Mean("gan.g_loss"), m.Mean("gan.d_labelled"),
      m.Mean("gan.d_generated"), m.Mean("setter_lag"), success().ProgressText());
  vitals.queue = static_cast<int64_t>(labels_.size());
  vitals.rejected = {{"other_source", other_source_}, {"dropped_pending", labeler_->dropped()}};
  if (labelled_report_ > 0) vitals.Headline("intermediate", intermediate);
  if (m.Get("gan.d_loss").count() > 0) vitals.Headline("d_loss", m.Mean("gan.d_loss"));
  labelled_report_ = intermediate_report_ = 0;
  return line;
}

}  // namespace

Status RunGoalGanLearner(const Config& cfg, const LearnerFlags& flags) {
  return process::RunRole(std::make_unique<GoalGanLearner>(cfg, flags), "setter_learner DDS teardown");
}

}  // namespace ssc::setter
