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
#include <span>
#include <string>

#include "common/base/config.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/dds/messages.h"
#include "env/env.h"

namespace ssc::actor {

// What a goal source may condition on, for one new episode.
struct EpisodeContext {
  const env::Env& env;                   // reset to the new episode; its spec gives the goal space
  float feasibility;                     // f ~ U(0,1), never exactly 0 or 1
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
  // Called by the actor between unrolls, never inside one: a learned source applies newer
  // parameters here (non-blocking). Fixed distributions have nothing to do.
  virtual Status OnUnrollBoundary() { return Status::Ok(); }
  // Called when an episode whose goal this source proposed ends.
  virtual void OnEpisodeEnd(const EpisodeOutcome& outcome) {}
};

// Uniform over [low, high] of every goal dimension.
class UniformGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalUniform; }
};

// The env's oracle (SampleValidGoal). An env that cannot know its valid goals is rejected at
// construction (CheckSupported), so Sample never silently falls back to another distribution.
class OracleGoalSource final : public GoalSource {
 public:
  // FailedPrecondition if `env` has no oracle.
  static Status CheckSupported(const env::Env& env);
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalOracle; }
};

// The env's desired distribution of this episode (paper section 4.3 "desired only" baseline).
class DesiredGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalDesired; }
};

// The source named by actor.goal_source. `probe` is an env of the run (reset), used to check
// the source works with it.
Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe);

}  // namespace ssc::actor
