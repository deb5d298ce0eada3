// Offline evaluation of solver parameters: episodes on the env's fixed eval goal distribution
// (SampleEvalGoal) with batched inference, no DDS. Used by tools/benchmarks on checkpoints.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "actor/policy.h"
#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc::actor {

struct EvalResult {
  int64_t episodes = 0;
  int64_t successes = 0;
  int64_t steps = 0;
  // Per finished episode, in finishing order: the goal (goal_dim floats), where the agent started
  // (its achieved goal before the first step; cleared unless the env reported one for every
  // episode) and whether it succeeded.
  int goal_dim = 0;
  std::vector<float> goals, starts;
  std::vector<uint8_t> succeeded;
  double success_rate() const { return episodes ? static_cast<double>(successes) / static_cast<double>(episodes) : 0.0; }
};

// Which goals the eval episodes get: the env's fixed eval distribution, its desired one (what a
// study of targeting the desired distribution, paper section 4.3, is judged on), or its valid
// ones (the oracle's, SampleValidGoal: the env must provide them).
enum class EvalGoals { kEval, kDesired, kValid };

// The uniform random policy as a SolverPolicy (all logits 0, no parameters): the baseline an
// eval of trained parameters is compared with, on the same episodes and the same action stream.
std::unique_ptr<SolverPolicy> UniformPolicy(int num_actions);

// Runs `episodes` eval episodes over actor.num_envs environments, seeds derived from `seed`
// only (the same episodes and goals for every set of parameters). Actions are sampled from
// softmax(logits / temperature): 1 is the policy as trained, 0 takes the most likely action
// (the first of ties).
Result<EvalResult> EvaluateSolver(const Config& cfg, SolverPolicy& policy, int64_t episodes, uint64_t seed,
                                  EvalGoals goals = EvalGoals::kEval, double temperature = 1.0);

}  // namespace ssc::actor
