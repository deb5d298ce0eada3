#include "setter_learner/setter_role.h"

#include <utility>

#include "common/base/log.h"
#include "common/nn/nn.h"

namespace ssc::setter {
namespace {

// The checkpoint counter of frames_ (a checkpoint from before it had none: 0).
constexpr char kFramesCounter[] = "received_frames";

}  // namespace

Status SetterRole::Init() {
  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::StartSingle(cfg_, "setter_learner"));
  nn::SetNumThreads(static_cast<int>(cfg_.Int("learner.threads")));
  SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg_.Str("env.name"), cfg_.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(std::string params_model, CreateTrainer(spec));

  ckpt_.emplace(rt_->run_dir(), "setter", static_cast<int>(cfg_.Int("setter.keep_checkpoints")),
                cfg_.Float("setter.checkpoint_interval_s"), /*every_updates=*/0);
  SSC_ASSIGN_OR_RETURN(std::optional<nn::Checkpoint> ckpt, ckpt_->Start(flags_.resume));
  if (ckpt) {
    SSC_RETURN_IF_ERROR(RestoreTrainer(*ckpt).WithContext("--resume"));
    if (auto it = ckpt->counters.find(kFramesCounter); it != ckpt->counters.end()) frames_ = it->second;
    log::Info("resumed from checkpoint: step {}", steps());
  } else {
    StartFresh();
  }
  steps_at_start_ = steps();
  frames_at_start_ = frames_;

  SSC_ASSIGN_OR_RETURN(auto pw,
                       process::ParamPublisher::Create(*rt_, dds::ParamsTopic::kSetter, std::move(params_model)));
  params_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto er, process::EpisodeResultStream::Create(*rt_, process::EpisodeShapeOf(spec)));
  episodes_.emplace(std::move(er));
  LogStart(spec);
  return Status::Ok();
}

Status SetterRole::Run() {
  process::LearnerLoopOptions o{.role = "setter_learner",
                                .step_noun = "step",
                                .max_steps = cfg_.Int("setter.max_updates"),
                                .publish_every = cfg_.Int("setter.publish_every"),
                                .report_interval_s = cfg_.Float("metrics.report_interval_s"),
                                // A loss that is off, or had no sample, reports null.
                                .meters = Meters(Meters::Empty::kNull)};
  DescribeLoop(o);
  o.meters.Declare("setter_lag", Meters::Show::kMinMeanMax);
  return process::LearnerLoop(*this, std::move(o), *params_, *rt_, *ckpt_).Run();
}

void SetterRole::Receive(const dds::EpisodeResult& e, Meters& meters) {
  ++received_;
  success_.Add(e.goal_source, e.reward, e.reward > 0.5f);
  // Eval episodes measure the solver; they never train the setter's role.
  if (e.goal_source == dds::kGoalEval) {
    ++eval_skipped_;
    return;
  }
  frames_ += e.episode_length;
  if (e.goal_source == own_source_ && e.setter_version >= 0)
    meters.Add("setter_lag", static_cast<double>(steps() - e.setter_version));
  Take(e);
}

Result<process::Fetched> SetterRole::Fetch(Meters& meters) {
  const bool can_step = BatchReady() && static_cast<double>(steps() - steps_at_start_) < StepsAllowed();
  const auto receive = [&](const dds::EpisodeResult& e) { Receive(e, meters); };
  Result<int64_t> got = can_step ? episodes_->Drain(receive) : episodes_->WaitAndDrain(0.5, receive);
  if (!got.ok()) return got.status();
  return can_step ? process::Fetched::kReady : process::Fetched::kNotYet;
}

nn::Checkpoint SetterRole::MakeCheckpoint() const {
  nn::Checkpoint ckpt = TrainerCheckpoint();
  ckpt.counters[kFramesCounter] = frames_;
  return ckpt;
}

std::string SetterRole::Report(const process::ReportInfo& info, JsonObject& record) {
  record.Add("received", received_).Add("frames", frames_);
  if (!frames_meter_) frames_meter_.emplace(info.start_s).Take(frames_at_start_, info.start_s);
  const MinMeanMax& lag = info.meters.Get("setter_lag");
  process::Vitals vitals{.frames_per_s = frames_meter_->Take(frames_, info.now),
                         .version = params_->published_version(),
                         .lag = lag.count() > 0 ? std::optional<double>(lag.mean()) : std::nullopt};
  std::string line = ReportRole(info, record, vitals);
  rt_->SetVitals(vitals);
  success_.Reset();
  return line;
}

Status SetterRole::Finish(Meters& meters) {
  (void)episodes_->Drain([&](const dds::EpisodeResult& e) { Receive(e, meters); });
  return AfterFinalDrain();
}

}  // namespace ssc::setter
