#include "common/rl/vtrace.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace ssc::rl {

VTraceReturns VTrace(const ArrayTB& log_rhos, const ArrayTB& discounts, const ArrayTB& rewards,
                     const ArrayTB& values, const Eigen::ArrayXf& bootstrap_value,
                     const VTraceClip& clip, const ArrayTB* cut_bootstrap) {
  const Eigen::Index T = log_rhos.rows();
  const Eigen::Index B = log_rhos.cols();
  SSC_CHECK_GE(T, 1);
  SSC_CHECK_EQ(discounts.rows(), T);
  SSC_CHECK_EQ(discounts.cols(), B);
  SSC_CHECK_EQ(rewards.rows(), T);
  SSC_CHECK_EQ(rewards.cols(), B);
  SSC_CHECK_EQ(values.rows(), T);
  SSC_CHECK_EQ(values.cols(), B);
  SSC_CHECK_EQ(bootstrap_value.size(), B);
  if (cut_bootstrap != nullptr) {
    SSC_CHECK_EQ(cut_bootstrap->rows(), T);
    SSC_CHECK_EQ(cut_bootstrap->cols(), B);
  }
  // r_t + b_t: the cut episode's bootstrap is, for the targets, part of the step's return.
  auto reward = [&](Eigen::Index t, Eigen::Index b) {
    return rewards(t, b) + (cut_bootstrap != nullptr ? (*cut_bootstrap)(t, b) : 0.0f);
  };

  // min(bar, ratio), or the ratio itself when the clip is off.
  auto clipped = [](const std::optional<float>& bar, float ratio) { return bar ? std::min(*bar, ratio) : ratio; };

  VTraceReturns out;
  out.vs.resize(T, B);
  out.pg_advantages.resize(T, B);
  for (Eigen::Index b = 0; b < B; ++b) {
    // acc = v_{t+1} - V(x_{t+1}); zero beyond the end (v_T = V(x_T)).
    float acc = 0.0f;
    for (Eigen::Index t = T - 1; t >= 0; --t) {
      const float ratio = std::exp(log_rhos(t, b));
      const float next_value = t + 1 < T ? values(t + 1, b) : bootstrap_value(b);
      const float delta = clipped(clip.rho_bar, ratio) * (reward(t, b) + discounts(t, b) * next_value - values(t, b));
      acc = delta + discounts(t, b) * clipped(clip.c_bar, ratio) * acc;
      out.vs(t, b) = values(t, b) + acc;
    }
    for (Eigen::Index t = 0; t < T; ++t) {
      const float vs_next = t + 1 < T ? out.vs(t + 1, b) : bootstrap_value(b);
      out.pg_advantages(t, b) = clipped(clip.pg_rho_bar, std::exp(log_rhos(t, b))) * (reward(t, b) + discounts(t, b) * vs_next - values(t, b));
    }
  }
  return out;
}

}  // namespace ssc::rl
