// V-trace off-policy targets (Espeholt et al. 2018, "IMPALA", section 4; the semantics of
// DeepMind's scalable_agent/vtrace.py). Standalone: plain [T, B] float arrays in, targets out;
// no autodiff. The targets are constants for the learner's gradient.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace ssc::rl {

// Time-major [T, B] arrays: row t holds step t of every trajectory in the batch.
using ArrayTB = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct VTraceClip {
  // rho_t = min(rho_bar, pi/mu); std::nullopt turns the clip off (scalable_agent's None).
  std::optional<float> rho_bar = 1.0f;
  // c_t = min(c_bar, pi/mu) (the "trace cutting" coefficient).
  std::optional<float> c_bar = 1.0f;
  // The importance weight of the policy-gradient advantage: min(pg_rho_bar, pi/mu).
  std::optional<float> pg_rho_bar = 1.0f;
};

struct VTraceReturns {
  ArrayTB vs;             // v_s, the V-trace value targets [T, B]
  ArrayTB pg_advantages;  // min(pg_rho_bar, r_s) (r_s + gamma_s v_{s+1} - V(x_s)) [T, B]
};

// log_rhos:  log pi(a_t|x_t) - log mu(a_t|x_t)                     [T, B]
// discounts: gamma_t = discount * (1 - done_t); 0 cuts the bootstrap [T, B]
// rewards:   r_t                                                   [T, B]
// values:    V(x_t) under the learner's current parameters          [T, B]
// bootstrap_value: V(x_T)                                           [B]
// cut_bootstrap (optional): b_t, the bootstrap of an episode cut at step t by its time limit
//   rather than ended (gamma V(x') for x' the cut episode's next state), 0 elsewhere [T, B].
//   The caller passes discounts(t) = 0 at such a step, so the trace still stops there (no c or
//   rho product flows from the next episode into the cut one) while the target keeps the value
//   of the steps the limit took away: b_t enters where gamma_t V(x_{t+1}) would.
//
//   delta_t       = rho_t (r_t + b_t + gamma_t V(x_{t+1}) - V(x_t))
//   v_s - V(x_s)  = delta_s + gamma_s c_s (v_{s+1} - V(x_{s+1}))      (scanned backwards)
//   A_s           = min(pg_rho_bar, r_s) (r_s + b_s + gamma_s v_{s+1} - V(x_s)),  v_T = V(x_T)
//
// All arrays must have the same shape (a programmer error otherwise) and T >= 1.
VTraceReturns VTrace(const ArrayTB& log_rhos, const ArrayTB& discounts, const ArrayTB& rewards,
                     const ArrayTB& values, const Eigen::ArrayXf& bootstrap_value,
                     const VTraceClip& clip = {}, const ArrayTB* cut_bootstrap = nullptr);

}  // namespace ssc::rl
