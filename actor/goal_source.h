// Where an actor's training goals come from (paper appendix A.2, "Solver-Actor loop"): for each
// new episode the actor draws f ~ U(0,1), takes the first observation and asks its GoalSource
// for a goal. One config key (actor.goal_source) picks the source by its registered name
// (below), which is the source's name in the IDL enum (dds::GoalSourceName), also the metrics
// category.
//
// The interface carries what every planned source needs: the episode's env, f and first
// observation (a conditioned setter), a hook between unrolls (applying newer setter or
// generator parameters without blocking), and the outcome of every episode it proposed (a Goal
// GAN's goal memory and its repeated attempts per goal, paper appendix D).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/dds/messages.h"
#include "env/env.h"

namespace ssc::process {
class Runtime;
}

namespace ssc::actor {

// What a goal source may condition on, for one new episode.
struct EpisodeContext {
  const env::Env& env;                   // reset to the new episode; its spec gives the goal space
  float feasibility;                     // models::SampleFeasibility: in (0, 1), never 0 or 1
  std::span<const uint8_t> first_observation;  // uint8 HWC
  std::span<const float> conditioning;         // env::kConditioningSize floats in [0,1]
};

// How an episode with a goal from this source ended.
struct EpisodeOutcome {
  std::span<const float> goal;
  float feasibility = 0.f;
  bool success = false;
  bool has_achieved = false;
  std::span<const float> achieved;  // valid when has_achieved
  uint64_t goal_id = 0;             // the source's goal_id() when it proposed the goal
};

class GoalSource {
 public:
  virtual ~GoalSource() = default;
  // Writes a goal of dimension env.spec().goal.dim into `goal`.
  virtual void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) = 0;
  virtual dds::GoalSource kind() const = 0;
  // Version of the model behind the goals (setter parameters); -1 for fixed distributions.
  virtual int64_t version() const { return -1; }
  // Id of the goal the last Sample wrote, carried in its episode result (EpisodeResult.goal_id):
  // a source that repeats a goal over several episodes (the Goal GAN's attempts) gives them one
  // id >= 1; 0 for the others.
  virtual uint64_t goal_id() const { return 0; }
  // Called once before the first episode when the actor waits for its peers
  // (actor.wait_for_params): a learned source blocks here until its first parameters arrive.
  virtual Status WaitUntilReady(double report_s) { return Status::Ok(); }
  // Called by the actor between unrolls, never inside one: a learned source applies newer
  // parameters here (non-blocking). Fixed distributions have nothing to do.
  virtual Status OnUnrollBoundary() { return Status::Ok(); }
  // Called when an episode whose goal this source proposed ends.
  virtual void OnEpisodeEnd(const EpisodeOutcome& outcome) {}
  // Adds this source's figures to the actor's metrics line (counts since the previous report)
  // and returns a short progress text ("" when it has none).
  virtual std::string Report(JsonObject& metrics) { return ""; }
};

// What a learned source needs beyond the env: the config and the process's runtime (its DDS
// node). Fixed distributions need neither; a source reads its own actor.* keys when a config is
// given and uses their defaults when none is.
struct GoalSourceDeps {
  const Config* config = nullptr;
  process::Runtime* runtime = nullptr;
};

// ---------------------------------------------------------------------------------------------
// Registry. Each source is one file under actor/ (uniform_goal_source.cc, ...) holding its class
// and one registration at namespace scope:
//   const GoalSourceRegistrar kUniform({dds::kGoalUniform, "doc", factory});
// Its name is dds::GoalSourceName(kind), the IDL enum's name, so the episode results and metrics
// of its episodes carry the name actor.goal_source picked. The files are whole-archived into
// every program linking ssc::actor (actor/CMakeLists.txt), so no registrar is dropped.

// Builds the source for a run. `probe` is an env of the run (reset), on which the factory checks
// the source works with it (an env without oracle goals refuses the oracle).
using GoalSourceFactory =
    std::function<Result<std::unique_ptr<GoalSource>>(env::Env& probe, const GoalSourceDeps& deps)>;

struct GoalSourceRegistration {
  dds::GoalSource kind;
  std::string doc;                               // one line
  GoalSourceFactory factory;                     // the sources it makes have this kind()
  std::string name = dds::GoalSourceName(kind);  // the registry's key: leave it to the default
};

// Adds a source to the registry; a duplicate name is a programmer error (aborts).
void RegisterGoalSource(GoalSourceRegistration registration);

struct GoalSourceRegistrar {
  explicit GoalSourceRegistrar(GoalSourceRegistration registration) { RegisterGoalSource(std::move(registration)); }
};

// Sorted names of every registered goal source: the values actor.goal_source may take.
std::vector<std::string> RegisteredGoalSources();
// nullptr if unknown.
const GoalSourceRegistration* FindGoalSource(const std::string& name);

// The source registered under `name` (actor.goal_source). An unknown name is NotFound listing
// the registered ones; a source that cannot run on `probe` or without `deps` says why.
Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe,
                                                   const GoalSourceDeps& deps = {});

}  // namespace ssc::actor
