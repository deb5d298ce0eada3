// The loop every learner runs, written once (the learner supplies a fetch and a step):
//
//   publish the initial parameters (actors start with them)
//   until shutdown or max_steps:
//     Fetch        -> a batch is ready / nothing yet / an error (kCancelled: shutdown, no error)
//     Step         -> named scalar stats into the Meters, the loss that must be finite
//                     (a non-finite one stops the loop with an error naming the step)
//     publish every publish_every steps, AfterStep, Checkpointer::MaybeSave
//     every report_interval_s: one metrics record and one progress line from the Meters and
//     the learner's own fields (Learner::Report), then the Meters are reset
//   Finish (the final drain), publish if the newest step is unpublished, the final report
//   ("final": true), the final checkpoint ("shutdown" or "end"), wait for the parameter acks,
//   "<role> stopping at <step> N (M this run)".
//
// The loop reaches the process only through ParamSink (a ParamPublisher) and RecordSink (the
// Runtime), and a Checkpointer, so a unit test drives it with a fake learner and no DDS.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "common/base/json.h"
#include "common/base/meters.h"
#include "common/base/status.h"
#include "common/nn/checkpoint.h"
#include "common/process/process.h"

namespace ssc::process {

enum class Fetched { kReady, kNotYet };

// What one step reports.
struct StepStats {
  double loss = 0.0;  // must be finite
  NamedScalars scalars;  // added to the loop's Meters ("loss.total", ...; a name may repeat)
};

// The parameters to publish; the view stays valid until the learner's next Step.
struct ParamsView {
  std::span<const float> blob;
  uint64_t layout_hash = 0;
};

// What a report gives the learner's Report hook.
struct ReportInfo {
  double now = 0.0;      // MonotonicSeconds() of this report
  double start_s = 0.0;  // MonotonicSeconds() when the loop started
  int64_t steps = 0;
  double steps_per_s = 0.0;  // since the previous report
  bool final = false;
  const Meters& meters;
};

class Learner {
 public:
  virtual ~Learner() = default;
  // The step counter (the published version; continues across --resume).
  virtual int64_t steps() const = 0;
  // Takes what has arrived (it may wait briefly, never long: shutdown and reports are checked
  // between calls). May add to `meters` (a lag of the received data, a wait time).
  virtual Result<Fetched> Fetch(Meters& meters) = 0;
  // One training step on the fetched batch; steps() counts it.
  virtual StepStats Step() = 0;
  virtual ParamsView Params() = 0;
  virtual nn::Checkpoint MakeCheckpoint() const = 0;
  // Adds the learner's own fields (counters, rates, success by source...) to the metrics
  // record, resets what it accumulates per report, and returns the progress line.
  virtual std::string Report(const ReportInfo& info, JsonObject& record) = 0;
  // After a finite step has been published (or not, by the cadence): periodic output of its own
  // (an error stops the loop at once, without the final report and checkpoint).
  virtual Status AfterStep() { return Status::Ok(); }
  // After the loop, before the final publish and report: the final drain and what the learner
  // writes once at the end (an error stops the run as AfterStep's does).
  virtual Status Finish(Meters& /*meters*/) { return Status::Ok(); }
};

struct LearnerLoopOptions {
  std::string role;                        // "solver_learner": the stopping line
  std::string step_noun = "update";        // "update" / "step": log lines, the non-finite error
  std::string loss_noun = "loss";          // the non-finite error: "non-finite <loss_noun> at ..."
  std::string params_noun = "parameters";  // a failed publish: "publishing <params_noun>: ..."
  int64_t max_steps = 0;                   // stop when steps() reaches it (0: never)
  int64_t publish_every = 1;
  double report_interval_s = 10.0;
  // The Meters the reports show, with their names declared (so every record has the same
  // fields) and their empty policy.
  Meters meters = Meters();
};

class LearnerLoop {
 public:
  LearnerLoop(Learner& learner, LearnerLoopOptions options, ParamSink& params, RecordSink& records,
              Checkpointer& checkpointer);
  // Runs to the end: the first error (a fetch's, a non-finite loss) after the final report and
  // checkpoint; a failed checkpoint or AfterStep/Finish at once.
  Status Run();

 private:
  Status Publish();
  void Report(bool final);

  Learner& learner_;
  LearnerLoopOptions options_;
  ParamSink& params_;
  RecordSink& records_;
  Checkpointer& checkpointer_;
  Cadence report_;
  RateMeter steps_meter_;
  double start_s_ = 0.0, train_s_ = 0.0;
};

}  // namespace ssc::process
