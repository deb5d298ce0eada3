// What the setter_learner process does whichever algorithm fills the setter's role (the setter
// and judge of learner.cc, the Goal GAN of goal_gan_learner.cc): the process runtime, the
// setter's checkpoints (runs/<name>/checkpoints/setter/, resumed with --resume), the parameter
// topic, the actors' episode results and the learner loop over them.
//
// Every episode result counts as received and towards the success by goal source; an eval
// episode measures the solver and goes no further; any other adds its env steps to the frames
// (the solver's x axis for the setter's curves, checkpointed so it continues across --resume)
// and, when its goal came from this role's goal source, its lag in published versions to the
// meter "setter_lag". What the episode then contributes is the role's (Take).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "common/base/config.h"
#include "common/base/json.h"
#include "common/base/meters.h"
#include "common/base/status.h"
#include "common/dds/dds.h"
#include "common/nn/checkpoint.h"
#include "common/process/learner_loop.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "setter_learner/learner.h"

namespace ssc::setter {

class SetterRole : public process::Learner {
 public:
  // process::RunRole's entry points.
  Status Init();
  Status Run();

  // process::Learner: what both roles do the same way.
  Result<process::Fetched> Fetch(Meters& meters) final;
  nn::Checkpoint MakeCheckpoint() const final;
  std::string Report(const process::ReportInfo& info, JsonObject& record) final;
  Status Finish(Meters& meters) final;

 protected:
  // `own_source`: the goal source whose episodes report this role's parameter versions.
  SetterRole(const Config& cfg, const LearnerFlags& flags, dds::GoalSource own_source)
      : cfg_(cfg), flags_(flags), own_source_(own_source) {}

  // Creates the trainer (the runtime is up and the threads are set) and returns the model name
  // its parameters are published under.
  virtual Result<std::string> CreateTrainer(const env::EnvSpec& spec) = 0;
  // Restores the trainer from a checkpoint of this role (--resume).
  virtual Status RestoreTrainer(const nn::Checkpoint& ckpt) = 0;
  // Without a checkpoint to resume from, before the first parameters are published.
  virtual void StartFresh() {}
  // The start-up log line, once the parameter topic and the episode results are open.
  virtual void LogStart(const env::EnvSpec& spec) const = 0;
  // The loop's loss and parameter nouns and the role's meters (declared before "setter_lag").
  virtual void DescribeLoop(process::LearnerLoopOptions& options) const = 0;

  // Fetch's pacing: a batch can be drawn, and the steps this run may take by what it received.
  virtual bool BatchReady() const = 0;
  virtual double StepsAllowed() const = 0;
  // What a non-eval episode result contributes (its frames and lag are counted already).
  virtual void Take(const dds::EpisodeResult& e) = 0;
  // The trainer's checkpoint (the frames counter is added to it).
  virtual nn::Checkpoint TrainerCheckpoint() const = 0;
  // Adds the role's fields to the metrics record ("received" and "frames" come first), fills
  // the monitor row's queue, rejections and headline in `vitals` (frames/s, version and lag
  // are set), resets what the role accumulates per report and returns the progress line.
  virtual std::string ReportRole(const process::ReportInfo& info, JsonObject& record, process::Vitals& vitals) = 0;
  // After the final drain: what the role writes once at the end.
  virtual Status AfterFinalDrain() { return Status::Ok(); }

  const Config& cfg() const { return cfg_; }
  process::Runtime& runtime() const { return *rt_; }
  // Steps of the trainer when this run started (after --resume).
  int64_t steps_at_start() const { return steps_at_start_; }
  int64_t eval_skipped() const { return eval_skipped_; }
  // Success by goal source since the last report (reset after ReportRole).
  const process::SuccessBySource& success() const { return success_; }

 private:
  void Receive(const dds::EpisodeResult& e, Meters& meters);

  const Config& cfg_;
  LearnerFlags flags_;
  dds::GoalSource own_source_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  std::optional<process::Checkpointer> ckpt_;
  std::optional<process::ParamPublisher> params_;
  std::optional<process::EpisodeResultStream> episodes_;
  int64_t steps_at_start_ = 0, frames_at_start_ = 0;
  std::optional<RateMeter> frames_meter_;  // frames_ per second, from the loop's start (the first report)
  process::SuccessBySource success_;       // since the last report
  // Env steps of the non-eval episodes received (continues across --resume).
  int64_t frames_ = 0;
  int64_t received_ = 0, eval_skipped_ = 0;
};

}  // namespace ssc::setter
