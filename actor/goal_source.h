// Where an actor's training goals come from (paper appendix A.2, "Solver-Actor loop"): for each
// new episode the actor draws f ~ U(0,1), takes the first observation and asks its GoalSource
// for a goal. One config key (actor.goal_source) picks the source; its name is the goal source's
// name in the IDL enum (dds::GoalSourceName), which is also the metrics category.
//
// The interface carries what every planned source needs: the episode's env, f and first
// observation (a conditioned setter), a hook between unrolls (applying newer setter or
// generator parameters without blocking), and the outcome of every episode it proposed (a Goal
// GAN's goal memory and its repeated attempts per goal, paper appendix D).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include "actor/density_cap.h"
#include "common/base/config.h"
#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/dds/messages.h"
#include "env/env.h"

namespace ssc::models {
class SetterNet;
}
namespace ssc::process {
class Runtime;
class ParamSubscriber;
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
};

class GoalSource {
 public:
  virtual ~GoalSource() = default;
  // Writes a goal of dimension env.spec().goal.dim into `goal`.
  virtual void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) = 0;
  virtual dds::GoalSource kind() const = 0;
  // Version of the model behind the goals (setter parameters); -1 for fixed distributions.
  virtual int64_t version() const { return -1; }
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

// Uniform over [low, high] of every goal dimension.
class UniformGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalUniform; }
};

// The env's oracle (SampleValidGoal). An env that cannot know its valid goals is rejected at
// construction (CheckSupported), so Sample never silently falls back to another distribution.
//
// For ablations of what a setter's unreachable goals cost the solver, the oracle can replace a
// share of its goals by goals no expert reaches (actor.oracle_invalid_share): either anywhere in
// the invalid part of the goal box, or within a distance of the valid region (a valid goal
// displaced by a uniform offset in [-near, near] per coordinate, actor.oracle_invalid_near):
// what a calibrated setter's low-f goals look like once the solver reaches the whole room.
struct OracleInvalidMix {
  double share = 0.0;  // probability that an episode's goal is an invalid one
  double near = 0.0;   // > 0: within this distance (goal units) of a valid goal; 0: anywhere
};
class OracleGoalSource final : public GoalSource {
 public:
  explicit OracleGoalSource(OracleInvalidMix mix = {}) : mix_(mix) {}
  // FailedPrecondition if `env` has no oracle, or cannot tell invalid goals when `mix` asks
  // for them.
  static Status CheckSupported(const env::Env& env, const OracleInvalidMix& mix = {});
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalOracle; }
  std::string Report(JsonObject& metrics) override;

 private:
  OracleInvalidMix mix_;
  int64_t invalid_drawn_ = 0, invalid_exhausted_ = 0;  // since the last report
};

// The env's desired distribution of this episode (paper section 4.3 "desired only" baseline).
class DesiredGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalDesired; }
};

// The newest setter from setter_learner (paper appendix A.2, "Solver-Actor loop"): a goal
// S(z, f) for the episode's f, conditioned on its first observation when the setter is
// (setter.conditioning); newer setter parameters are applied between unrolls. With
// actor.wait_for_params it waits for the first snapshot, so every setter goal has a known
// version; if the setter learner goes away it keeps using the last one it had.
class SetterGoalSource final : public GoalSource {
 public:
  static Result<std::unique_ptr<GoalSource>> Create(const Config& cfg, const env::EnvSpec& spec, process::Runtime& rt);
  ~SetterGoalSource() override;
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalSetter; }
  int64_t version() const override;
  Status WaitUntilReady(double report_s) override;
  Status OnUnrollBoundary() override;
  std::string Report(JsonObject& metrics) override;

 private:
  SetterGoalSource(std::unique_ptr<models::SetterNet> net, std::unique_ptr<process::ParamSubscriber> params,
                   process::Runtime& rt, double density_cap);
  std::unique_ptr<models::SetterNet> net_;
  std::unique_ptr<process::ParamSubscriber> params_;
  process::Runtime& rt_;
  std::optional<DensityCap> cap_;
  std::vector<float> z_;
};

// What a learned source needs beyond the env: the config and the process's runtime (its DDS
// node). Fixed distributions need neither.
struct GoalSourceDeps {
  const Config* config = nullptr;
  process::Runtime* runtime = nullptr;
};

// The source named by actor.goal_source. `probe` is an env of the run (reset), used to check
// the source works with it.
Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe,
                                                   const GoalSourceDeps& deps = {});

}  // namespace ssc::actor
