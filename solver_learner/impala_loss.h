// The IMPALA actor-critic loss over a time-major batch (Espeholt et al. 2018, and DeepMind's scalable_agent vtrace.py):
//   policy gradient   -sum_s log pi(a_s|x_s) A_s
//   baseline          0.5 * baseline_cost * sum_s (v_s - V(x_s))^2
//   entropy           entropy_cost * sum_s sum_a pi log pi
// with v_s and A_s from V-trace (common/rl/vtrace.h), constants for the gradient. Sums run
// over all T*B steps, as scalable_agent does.
#pragma once

#include "common/nn/nn.h"
#include "common/rl/vtrace.h"
#include "solver_learner/batch.h"

namespace ssc::solver {

struct ImpalaLossOptions {
  float discount = 0.99f;       // gamma; the trajectory's discounts (0/1) are multiplied by it
  float baseline_cost = 0.5f;
  float entropy_cost = 0.01f;
  rl::VTraceClip clip;          // rho_bar, c_bar, pg_rho_bar (1 by default)
  // An episode cut by its step limit (TrajectoryBatch::truncated) did not reach a terminal
  // state: with this on, its last step's target bootstraps with discount * V(x_t) instead of
  // stopping at the reward; the trace still stops at the cut. Set by learner.bootstrap_time_limit,
  // whose doc (trainer_keys.cc) gives the measured cost of turning it on: on the trivial corridor
  // the bootstrap makes every state worth about gamma^(steps to the goal) (~0.85), and the
  // advantages of moving toward or away from the goal differ by a few hundredths.
  bool bootstrap_time_limit = false;
};

// V-trace targets of one batch under the learner's current outputs.
struct ImpalaTargets {
  rl::ArrayTB vs;             // [T, B]
  rl::ArrayTB pg_advantages;  // [T, B]
  rl::ArrayTB log_rhos;       // [T, B]: log pi(a) - log mu(a)
};

struct ImpalaLoss {
  nn::Tensor total;          // [1], to Backward()
  float policy_loss = 0.f;
  float baseline_loss = 0.f;
  float entropy_loss = 0.f;  // entropy_cost * sum pi log pi
  float mean_entropy = 0.f;  // per step, nats
  float mean_value = 0.f;
  float mean_vs = 0.f;
  float mean_rho = 0.f;      // mean importance ratio pi/mu (before clipping)
  float clipped_fraction = 0.f;  // fraction of steps with pi/mu > rho_bar
};

// logits: (T+1)*B rows of A (any shape with that many elements, time-major, e.g. [T+1,B,A]);
// values: (T+1)*B elements, time-major. Row T*B+b is the bootstrap of trajectory b.
ImpalaTargets ComputeImpalaTargets(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                                   const ImpalaLossOptions& options);
// The loss graph with given targets (exposed so a test can hold the targets fixed).
ImpalaLoss BuildImpalaLoss(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                           const ImpalaTargets& targets, const ImpalaLossOptions& options);
// Both steps.
ImpalaLoss BuildImpalaLoss(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                           const ImpalaLossOptions& options);

}  // namespace ssc::solver
