// "trivial": a smoke-test env, solvable by a learner in a few thousand steps.
// A 1D corridor of `size` cells (default 5); the agent starts on a random cell and moves
// left (action 0) or right (action 1); walking into an end is a no-op. Goal: a position in
// [0, size-1] (dim 1); success when the agent's cell index is within 0.5 of it. The achieved
// goal is always the agent's cell index. Observation 1 x size x 3: floor grey, agent white.
#pragma once

#include <optional>

#include "env/env.h"
#include "env/trivial/trivial_spec.h"

namespace ssc::env {

class TrivialEnv : public Env {
 public:
  explicit TrivialEnv(const TrivialConfig& config);
  int position() const { return pos_; }
  int size() const { return size_; }

 protected:
  void DoReset(Rng& rng) override;
  void DoStep(int action) override;
  void DoObserve(std::span<uint8_t> out) const override;
  bool DoAchievedGoal(std::span<float> out) const override;
  bool DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const override;
  bool DoSampleValidGoal(Rng& rng, std::span<float> out) const override;
  std::optional<bool> DoIsValidGoal(std::span<const float> goal) const override;
  void DoSampleDesiredGoal(Rng& rng, std::span<float> out) const override;
  void DoSampleEvalGoal(Rng& rng, std::span<float> out) const override;

 private:
  int size_;
  int pos_ = 0;
};

}  // namespace ssc::env
