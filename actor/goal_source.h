// Where an actor's training goals come from (DESIGN.md "What the user runs"): for each new
// episode the actor draws f ~ U(0,1), takes the first observation and asks its GoalSource for a
// goal. This issue provides "random" (uniform over the goal bounds) and "oracle" (the env's
// valid goals); the setter issue adds setter / desired / goal_gan behind the same interface and
// uses the OnUnrollBoundary hook to apply newer setter parameters between unrolls.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "common/base/config.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "env/env.h"

namespace ssc::actor {

// What a goal source may condition on, for one new episode.
struct EpisodeContext {
  const env::Env& env;                   // reset to the new episode; its spec gives the goal space
  float feasibility;                     // f ~ U(0,1), never exactly 0 or 1
  std::span<const uint8_t> first_observation;  // uint8 HWC
  std::span<const float> conditioning;         // env::kConditioningSize floats in [0,1]
};

// Values match EpisodeResult.goal_source on the wire (common/dds/messages.h GoalSource).
enum class GoalSourceKind : uint8_t { kRandom = 0, kOracle = 1, kSetter = 2, kDesired = 3, kGoalGan = 4 };
const char* GoalSourceName(GoalSourceKind kind);

class GoalSource {
 public:
  virtual ~GoalSource() = default;
  // Writes a goal of dimension env.spec().goal.dim into `goal`.
  virtual void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) = 0;
  virtual GoalSourceKind kind() const = 0;
  // Version of the model behind the goals (setter parameters); -1 for fixed distributions.
  virtual int64_t version() const { return -1; }
  // Called by the actor between unrolls, never inside one: a learned source applies newer
  // parameters here (non-blocking). Fixed distributions have nothing to do.
  virtual void OnUnrollBoundary() {}
};

// Uniform over [low, high] of every goal dimension.
class RandomGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  GoalSourceKind kind() const override { return GoalSourceKind::kRandom; }
};

// The env's oracle (SampleValidGoal). An env that cannot know its valid goals is rejected at
// construction (CheckSupported), so Sample never silently falls back to another distribution.
class OracleGoalSource final : public GoalSource {
 public:
  // FailedPrecondition if `env` has no oracle.
  static Status CheckSupported(const env::Env& env);
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  GoalSourceKind kind() const override { return GoalSourceKind::kOracle; }
};

// "random" | "oracle" (actor.goal_source). `probe` is an env of the run, used to check the
// source works with it. Unknown names are an error listing the known ones.
Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe);

}  // namespace ssc::actor
