#include "common/process/learner_loop.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "common/base/check.h"
#include "common/base/log.h"

namespace ssc::process {

LearnerLoop::LearnerLoop(Learner& learner, LearnerLoopOptions options, ParamSink& params, RecordSink& records,
                         Checkpointer& checkpointer)
    : learner_(learner), options_(std::move(options)), params_(params), records_(records),
      checkpointer_(checkpointer), report_(options_.report_interval_s) {
  SSC_CHECK_GE(options_.publish_every, 1);
}

Status LearnerLoop::Publish() {
  const ParamsView p = learner_.Params();
  return params_.Publish(learner_.steps(), p.blob, p.layout_hash);
}

void LearnerLoop::Report(bool final) {
  const double now = MonotonicSeconds();
  report_.Mark(now);
  const int64_t steps = learner_.steps();
  const double steps_per_s = steps_meter_.Take(steps, now);
  JsonObject m;
  // Seconds since start at full precision ("t", unix seconds, is printed with 6 digits).
  m.Add("elapsed_s", now - start_s_)
      .Add("updates", steps)
      .Add("version", params_.published_version())
      .Add("updates_per_s", steps_per_s)
      .Add("train_fraction", train_s_ / std::max(1e-9, now - start_s_));
  options_.meters.AddTo(m);
  const std::string line = learner_.Report(
      ReportInfo{.now = now, .start_s = start_s_, .steps = steps, .steps_per_s = steps_per_s, .final = final,
                 .meters = options_.meters},
      m);
  if (final) m.Add("final", true);
  log::Info("{}", line);
  records_.Report(std::move(m));
  options_.meters.Reset();
}

Status LearnerLoop::Run() {
  SSC_RETURN_IF_ERROR(Publish());  // actors start with the current parameters
  start_s_ = MonotonicSeconds();
  report_.Mark(start_s_);
  const int64_t steps_at_start = learner_.steps();
  steps_meter_ = RateMeter(start_s_);
  steps_meter_.Take(steps_at_start, start_s_);
  const auto make_ckpt = [this] { return learner_.MakeCheckpoint(); };
  const auto more = [&] { return options_.max_steps == 0 || learner_.steps() < options_.max_steps; };
  Status result = Status::Ok();
  while (!Runtime::StopRequested() && more()) {
    Result<Fetched> fetched = learner_.Fetch(options_.meters);
    if (!fetched.ok()) {
      if (fetched.status().code() != StatusCode::kCancelled) result = fetched.status();
      break;
    }
    if (*fetched == Fetched::kReady) {
      const double t0 = MonotonicSeconds();
      const StepStats st = learner_.Step();
      train_s_ += MonotonicSeconds() - t0;
      options_.meters.Add(st.scalars);
      if (!std::isfinite(st.loss)) {
        result = Internal("non-finite " + options_.loss_noun + " at " + options_.step_noun + " " +
                          std::to_string(learner_.steps()));
        break;
      }
      if (learner_.steps() % options_.publish_every == 0) {
        if (Status s = Publish(); !s.ok()) log::Warn("publishing {}: {}", options_.params_noun, s.message());
      }
      SSC_RETURN_IF_ERROR(learner_.AfterStep());
      SSC_RETURN_IF_ERROR(checkpointer_.MaybeSave(learner_.steps(), make_ckpt));
    }
    if (report_.Due(MonotonicSeconds())) Report(/*final=*/false);
  }
  SSC_RETURN_IF_ERROR(learner_.Finish(options_.meters));
  if (params_.published_version() != learner_.steps()) (void)Publish();
  Report(/*final=*/true);
  SSC_RETURN_IF_ERROR(checkpointer_.Save(learner_.steps(), learner_.MakeCheckpoint(),
                                         Runtime::StopRequested() ? "shutdown" : "end"));
  params_.WaitForAcks(1.0);
  log::Info("{} stopping at {} {} ({} this run)", options_.role, options_.step_noun, learner_.steps(),
            learner_.steps() - steps_at_start);
  return result;
}

}  // namespace ssc::process
