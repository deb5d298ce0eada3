#include "solver_learner/impala_loss.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace ssc::solver {
namespace {

// Views of the first T*B rows (the steps) of time-major model outputs.
struct StepViews {
  nn::Tensor logits;  // [T*B, A]
  nn::Tensor values;  // [T*B, 1]
};

StepViews Steps(nn::Tensor logits, nn::Tensor values, const BatchShape& s) {
  const int64_t rows = static_cast<int64_t>(s.unroll_length + 1) * s.batch_size;
  const int64_t steps = static_cast<int64_t>(s.unroll_length) * s.batch_size;
  SSC_CHECK_EQ(logits.size(), rows * s.num_actions);
  SSC_CHECK_EQ(values.size(), rows);
  nn::Tensor l = nn::Reshape(logits, {rows, s.num_actions});
  nn::Tensor v = nn::Reshape(values, {rows, 1});
  return {nn::Slice(l, 0, 0, steps), nn::Slice(v, 0, 0, steps)};
}

// log softmax(logits)[action], in double for the behaviour policy.
double LogProb(std::span<const float> logits, int action) {
  double mx = logits[0];
  for (float x : logits) mx = std::max<double>(mx, x);
  double sum = 0.0;
  for (float x : logits) sum += std::exp(static_cast<double>(x) - mx);
  return static_cast<double>(logits[static_cast<size_t>(action)]) - mx - std::log(sum);
}

}  // namespace

ImpalaTargets ComputeImpalaTargets(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                                   const ImpalaLossOptions& options) {
  const BatchShape& s = batch.shape;
  const int T = s.unroll_length, B = s.batch_size, A = s.num_actions;
  SSC_CHECK_EQ(logits.size(), static_cast<int64_t>(T + 1) * B * A);
  SSC_CHECK_EQ(values.size(), static_cast<int64_t>(T + 1) * B);
  const float* lp = logits.data();
  const float* vp = values.data();
  rl::ArrayTB log_rhos(T, B), discounts(T, B), rewards(T, B), v(T, B), cut = rl::ArrayTB::Zero(T, B);
  Eigen::ArrayXf bootstrap(B);
  for (int t = 0; t < T; ++t) {
    for (int b = 0; b < B; ++b) {
      const size_t row = static_cast<size_t>(t) * B + b;
      const int a = batch.actions[row];
      const double log_pi = LogProb({lp + row * A, static_cast<size_t>(A)}, a);
      const double log_mu = LogProb({batch.behaviour_logits.data() + row * A, static_cast<size_t>(A)}, a);
      log_rhos(t, b) = static_cast<float>(log_pi - log_mu);
      discounts(t, b) = options.discount * batch.discounts[row];
      rewards(t, b) = batch.rewards[row];
      v(t, b) = vp[row];
      if (batch.truncated[row] && options.bootstrap_time_limit) {
        // Observation t+1 is the next episode's first: the unroll does not carry the cut
        // episode's state after its last action (that would be a frame per cut, 768 of the
        // ~17.4 kB of a location2d unroll, and one more LSTM step per cut here). V(x_t), the
        // value of the last observation the policy acted on, is the estimate at hand.
        cut(t, b) = options.discount * vp[row];
        discounts(t, b) = 0.0f;  // the actor sends 0 too (validated): the trace stops at the cut
      }
    }
  }
  for (int b = 0; b < B; ++b) bootstrap(b) = vp[static_cast<size_t>(T) * B + b];
  rl::VTraceReturns r = rl::VTrace(log_rhos, discounts, rewards, v, bootstrap, options.clip, &cut);
  return {std::move(r.vs), std::move(r.pg_advantages), std::move(log_rhos)};
}

ImpalaLoss BuildImpalaLoss(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                           const ImpalaTargets& targets, const ImpalaLossOptions& options) {
  const BatchShape& s = batch.shape;
  const int64_t steps = static_cast<int64_t>(s.unroll_length) * s.batch_size;
  SSC_CHECK_EQ(targets.vs.size(), steps);
  SSC_CHECK_EQ(targets.pg_advantages.size(), steps);
  nn::Graph& g = *logits.graph();
  const StepViews sv = Steps(logits, values, s);

  // Row-major [T, B] arrays flatten to the same t*B+b order as the step rows.
  const std::span<const float> adv(targets.pg_advantages.data(), static_cast<size_t>(steps));
  const std::span<const float> vs(targets.vs.data(), static_cast<size_t>(steps));
  nn::Tensor log_pi = nn::LogProbOf(sv.logits, std::span<const int32_t>(batch.actions.data(), static_cast<size_t>(steps)));
  nn::Tensor policy = -nn::Sum(log_pi * g.Constant({steps, 1}, adv));
  nn::Tensor baseline =
      (0.5f * options.baseline_cost) * nn::Sum(nn::Square(sv.values - g.Constant({steps, 1}, vs)));
  nn::Tensor entropy = nn::CategoricalEntropy(sv.logits);  // [T*B, 1], -sum p log p
  nn::Tensor entropy_loss = -options.entropy_cost * nn::Sum(entropy);

  ImpalaLoss out;
  out.total = policy + baseline + entropy_loss;
  out.policy_loss = policy.item();
  out.baseline_loss = baseline.item();
  out.entropy_loss = entropy_loss.item();
  out.mean_entropy = static_cast<float>(entropy.Matrix().cast<double>().mean());
  out.mean_value = static_cast<float>(sv.values.Matrix().cast<double>().mean());
  out.mean_vs = static_cast<float>(targets.vs.cast<double>().mean());
  const float rho_bar = options.clip.rho_bar.value_or(INFINITY);
  double ratio_sum = 0.0;
  int64_t clipped = 0;
  for (int64_t i = 0; i < steps; ++i) {
    const double ratio = std::exp(static_cast<double>(targets.log_rhos.data()[i]));
    ratio_sum += ratio;
    clipped += ratio > rho_bar ? 1 : 0;
  }
  out.mean_rho = static_cast<float>(ratio_sum / static_cast<double>(steps));
  out.clipped_fraction = static_cast<float>(static_cast<double>(clipped) / static_cast<double>(steps));
  return out;
}

ImpalaLoss BuildImpalaLoss(nn::Tensor logits, nn::Tensor values, const TrajectoryBatch& batch,
                           const ImpalaLossOptions& options) {
  return BuildImpalaLoss(logits, values, batch, ComputeImpalaTargets(logits, values, batch, options), options);
}

}  // namespace ssc::solver
