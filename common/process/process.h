// What every role (actor, solver_learner, setter_learner) does around its own loop, once:
//
//   int main(argc, argv)  -> process::Main: flags, --config/--set, the role's Run, exit code
//   Runtime::Start        -> run directory, log, metrics file, SIGINT/SIGTERM handling, the
//                            effective config, the DDS node and the status heartbeat
//   Runtime::StartSingle  -> the same for a role of which one runs per experiment (the learners):
//                            refuses to start while another of its role runs (peer_status.h)
//   Cadence               -> report and checkpoint timing
//   Checkpointer          -> atomic checkpoints every N seconds / updates and at the end
//   ParamPublisher        -> versioned parameter snapshots (version, learner run id, layout hash)
//   ParamSubscriber       -> the newest snapshot, applied between units of work, never blocking
//                            once a first one has arrived
//   EpisodeResultStream   -> the episode results of every actor, drained without waiting
//   SuccessBySource       -> success rates by goal source for metrics and the progress line
//   RunRole               -> Init, Run, then a bounded DDS teardown
//   LearnerLoop           -> (learner_loop.h) what every learner does around its fetch and step
//
// A role is a class with `Status Init()` and `Status Run()` that owns a Runtime (declared first,
// so its DDS node outlives the role's readers and writers).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/config.h"
#include "common/base/flags.h"
#include "common/base/json.h"
#include "common/base/meters.h"
#include "common/base/run_dir.h"
#include "common/base/shutdown.h"
#include "common/base/status.h"
#include "common/dds/dds.h"
#include "common/nn/checkpoint.h"
#include "common/process/peer_status.h"
#include "env/env_spec.h"

namespace ssc::process {

// ---------------------------------------------------------------------------------------------
// main()

struct ProgramSpec {
  std::string name;     // "actor"
  std::string summary;  // one line for --help
  // Declares the role's own flags (beyond --config, --set, --help, --print-config).
  std::function<void(Flags&)> declare_flags;
};
using RoleBody = std::function<Status(const Config& cfg, const Flags& flags)>;
// Parses the flags, loads the config, runs `body` and turns its Status into the exit code (0, or
// 2 with a one-line "<name>: error: ..." message).
int Main(int argc, char** argv, const ProgramSpec& spec, const RoleBody& body);

// ---------------------------------------------------------------------------------------------
// Where a learner's parameters and metrics records go (learner_loop.h): a ParamPublisher and
// the Runtime in a process, counters in a unit test.

class ParamSink {
 public:
  virtual ~ParamSink() = default;
  virtual Status Publish(int64_t version, std::span<const float> blob, uint64_t layout_hash) = 0;
  virtual int64_t published_version() const = 0;  // -1 before the first
  virtual void WaitForAcks(double timeout_s) = 0;
};

class RecordSink {
 public:
  virtual ~RecordSink() = default;
  virtual void Report(JsonObject fields) = 0;
};

// ---------------------------------------------------------------------------------------------
// Runtime: one per process.

// Every process sends a heartbeat on ssc_status every status.heartbeat_s seconds from a thread
// of its own (so a long step or a blocked write never reads as a lost process): its state, the
// role's Vitals, the DDS reject counts and the last warning logged (peer_status.h has the JSON).
// The last one, at exit, says "stopped". The learners also read every heartbeat (the check
// below) and list the peers they have not heard for a while in theirs, so a monitor started
// after a process died still shows it; actors only write: every reader of the topic receives
// every process's heartbeat, and N actors reading would make that N^2.
class StatusService;

// How long a learner listens for another of its role before it starts, in heartbeat periods:
// two heartbeats of a running one, or the claims of one starting at the same time, arrive.
inline constexpr double kClaimBeats = 2.5;

class Runtime : public RecordSink {
 public:
  // `role` names the process's files (runs/<name>/<role>[_<id>].log ...) and its status key;
  // `indexed` roles (actors) carry their id in the file names.
  static Result<std::unique_ptr<Runtime>> Start(const Config& cfg, const std::string& role, uint32_t id,
                                                bool indexed);
  // A role of which one process runs per experiment (solver_learner, setter_learner). Before it
  // touches the run directory or publishes anything but its status, it listens kClaimBeats
  // heartbeat periods, its own heartbeats saying "starting". It refuses (an error naming the
  // other's host and pid) when it hears another process of its role that runs, or that is
  // starting too and StartsBefore it: of two started at once exactly one goes on. Only
  // heartbeats heard in that window count, so a learner killed a moment ago (it sends nothing)
  // never blocks its replacement.
  static Result<std::unique_ptr<Runtime>> StartSingle(const Config& cfg, const std::string& role);
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;
  ~Runtime();

  const Config& config() const { return cfg_; }
  const std::string& name() const { return name_; }  // "actor_3", "solver_learner"
  const RunDir& run_dir() const { return ctx_.run_dir; }
  dds::Node& node() { return *node_; }
  uint64_t run_id() const { return node_->run_id(); }
  double start_s() const { return start_s_; }
  // Seeds for this process's streams: experiment.seed mixed with `salt` (and the run id when
  // `per_run`, so a restarted actor does not replay its episodes).
  uint64_t Seed(uint64_t salt, bool per_run = false) const;

  // One metrics record (with the DDS reject counters added) written to the metrics file.
  void Report(JsonObject fields) override;
  // What the monitor shows of this role from now on (sent with every heartbeat).
  void SetVitals(const Vitals& vitals);
  // kRunning, or kWaiting with what for ("solver parameters").
  void SetState(std::string_view state, std::string waiting_for = "");
  // A heartbeat now, with `fields` as its detail.
  void Heartbeat(const JsonObject& fields);

  static bool StopRequested() { return Shutdown::Requested(); }

 private:
  explicit Runtime(const Config& cfg);
  Status StartStatus(std::string_view state, bool listen);
  Status ClaimSingle();
  const Config& cfg_;
  std::string name_;
  ProcessContext ctx_;
  double start_s_ = 0.0;
  std::unique_ptr<dds::Node> node_;
  std::unique_ptr<StatusService> status_;  // after node_: stops before the node goes
};

// ---------------------------------------------------------------------------------------------
// Cadences and checkpoints.

// True once every `interval_s` seconds (monotonic clock).
class Cadence {
 public:
  explicit Cadence(double interval_s = 1.0) : interval_s_(interval_s), last_s_(MonotonicSeconds()) {}
  bool Due(double now) const { return now - last_s_ >= interval_s_; }
  void Mark(double now) { last_s_ = now; }
  // Due and, if so, marked.
  bool Take(double now) {
    if (!Due(now)) return false;
    Mark(now);
    return true;
  }

 private:
  double interval_s_;
  double last_s_;
};

// A learner's checkpoints in runs/<name>/checkpoints/<model>/: every `interval_s` seconds,
// optionally every `every_updates` updates, and at the end. Writes are atomic (nn::CheckpointDir).
class Checkpointer {
 public:
  Checkpointer(const RunDir& run_dir, const std::string& model, int keep, double interval_s, int64_t every_updates);
  // Saves if the interval has passed or `step` is a multiple of every_updates.
  Status MaybeSave(int64_t step, const std::function<nn::Checkpoint()>& make);
  Status Save(int64_t step, const nn::Checkpoint& ckpt, const char* why);
  Result<nn::Checkpoint> LoadNewest() const { return dir_.LoadNewest(); }
  // The start of a learner: with `resume`, the newest valid checkpoint (an error naming
  // --resume if there is none); without, nothing, and the checkpoints of an earlier run in the
  // folder are moved aside (nn::CheckpointDir::SetAside, logged) so this run's own are kept.
  Result<std::optional<nn::Checkpoint>> Start(bool resume);
  const nn::CheckpointDir& dir() const { return dir_; }

 private:
  std::string model_;
  nn::CheckpointDir dir_;
  Cadence interval_;
  int64_t every_updates_;
  int64_t last_saved_step_ = -1;
};

// ---------------------------------------------------------------------------------------------
// Parameters.

class ParamPublisher : public ParamSink {
 public:
  static Result<ParamPublisher> Create(Runtime& rt, dds::ParamsTopic topic, std::string model);
  // Publishes snapshot `version` (the learner's update count, continuing across --resume).
  Status Publish(int64_t version, std::span<const float> blob, uint64_t layout_hash) override;
  int64_t published_version() const override { return published_version_; }
  void WaitForAcks(double timeout_s) override { (void)writer_.WaitForAcks(timeout_s); }

 private:
  ParamPublisher(dds::TopicWriter<dds::Parameters> w, uint64_t run_id, std::string model)
      : writer_(std::move(w)), run_id_(run_id), model_(std::move(model)) {}
  dds::TopicWriter<dds::Parameters> writer_;
  uint64_t run_id_;
  std::string model_;
  int64_t published_version_ = -1;
};

// Loads a snapshot's blob into the consumer's model; an error (wrong layout) is logged and the
// snapshot ignored.
using ParamLoader = std::function<Status(std::span<const float> blob, uint64_t layout_hash)>;

class ParamSubscriber {
 public:
  // `what` names the producer in log lines ("solver", "setter"). Snapshots of another layout,
  // size or model name (the publisher's ParamPublisher model) are counted and dropped.
  static Result<ParamSubscriber> Create(Runtime& rt, dds::ParamsTopic topic, std::string what, uint64_t layout_hash,
                                        size_t num_params, std::string model);
  // Applies the newest snapshot if it is newer than the one in use (or from a new learner run).
  // Waits up to wait_s for one (0: never waits). True if one was applied.
  Result<bool> Poll(double wait_s, const ParamLoader& load);
  // Blocks until a first snapshot is applied or shutdown, logging "waiting for <what>" every
  // report_s seconds and sending heartbeats meanwhile.
  Status WaitForFirst(Runtime& rt, double report_s, const ParamLoader& load);
  int64_t version() const { return version_; }  // -1 before the first snapshot
  uint64_t learner_run_id() const { return learner_run_id_; }
  int64_t applied() const { return applied_; }  // snapshots applied so far

 private:
  ParamSubscriber(dds::TopicReader<dds::Parameters> r, std::string what) : reader_(std::move(r)), what_(std::move(what)) {}
  dds::TopicReader<dds::Parameters> reader_;
  std::string what_;
  int64_t version_ = -1;
  uint64_t learner_run_id_ = 0;
  int64_t applied_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Episode results.

// The goal box every received goal of `spec`'s env must lie in (validate.h, kGoalBoxMargin).
inline dds::GoalBox GoalBoxOf(const env::EnvSpec& spec) { return {spec.goal.low, spec.goal.high}; }

// What an episode result of `spec`'s env looks like to the learners' validators: observation,
// conditioning and goal shapes, the goal box and the step limit. Inline, as
// models::SetterEnvSpec::Of: env_spec.h is plain data and process links nothing of env.
inline dds::EpisodeShape EpisodeShapeOf(const env::EnvSpec& spec) {
  return {.height = spec.height, .width = spec.width, .channels = spec.channels,
          .cond_size = env::kConditioningSize, .goal_dim = spec.goal.dim, .goal_box = GoalBoxOf(spec),
          .max_episode_length = spec.max_steps};
}

class EpisodeResultStream {
 public:
  static Result<EpisodeResultStream> Create(Runtime& rt, const dds::EpisodeShape& shape);
  // Hands every episode result that has arrived to `fn` (never waits). Returns how many.
  Result<int64_t> Drain(const std::function<void(const dds::EpisodeResult&)>& fn);
  // Waits up to timeout_s for at least one, then drains.
  Result<int64_t> WaitAndDrain(double timeout_s, const std::function<void(const dds::EpisodeResult&)>& fn);
  int64_t received() const { return received_; }

 private:
  explicit EpisodeResultStream(dds::TopicReader<dds::EpisodeResult> r) : reader_(std::move(r)) {}
  dds::TopicReader<dds::EpisodeResult> reader_;
  std::vector<dds::Loaned<dds::EpisodeResult>> got_;
  int64_t received_ = 0;
};

// Episodes and success by goal source (the categories of dds::kGoalSources).
class SuccessBySource {
 public:
  void Add(dds::GoalSource source, double episode_return, bool success) {
    tally_.Add(dds::GoalSourceName(source), episode_return, success);
  }
  // success_<source> for every source seen, plus "episode" (counts and returns).
  void AddTo(JsonObject& m) const;
  // " oracle=0.83 eval=0.81" (or " -" when there were no episodes).
  std::string ProgressText() const;
  const EpisodeTally& tally() const { return tally_; }
  void Reset() { tally_.Reset(); }

 private:
  EpisodeTally tally_;
};

// ---------------------------------------------------------------------------------------------
// Running a role.

// Init, Run, then destroys the role under a teardown watchdog: deleting DDS readers can block in
// Cyclone 0.10 while peers keep writing; by then metrics and checkpoints are complete, so the
// process leaves after `teardown_s` seconds instead of hanging.
template <class Role>
Status RunRole(std::unique_ptr<Role> role, const char* what, double teardown_s = 5.0) {
  SSC_RETURN_IF_ERROR(role->Init());
  Status result = role->Run();
  TeardownWatchdog watchdog(teardown_s, result.ok() ? 0 : 2, what);
  role.reset();
  return result;
}

}  // namespace ssc::process
