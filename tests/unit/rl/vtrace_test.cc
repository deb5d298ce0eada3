#include "common/rl/vtrace.h"

#include <gtest/gtest.h>

#include <cmath>

#include "common/base/rng.h"

namespace ssc::rl {
namespace {

ArrayTB Col(std::initializer_list<float> v) {
  ArrayTB a(static_cast<Eigen::Index>(v.size()), 1);
  Eigen::Index i = 0;
  for (float x : v) a(i++, 0) = x;
  return a;
}
Eigen::ArrayXf Vec(std::initializer_list<float> v) {
  Eigen::ArrayXf a(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (float x : v) a(i++) = x;
  return a;
}
constexpr VTraceClip kNoClip{std::nullopt, std::nullopt, std::nullopt};

TEST(VTraceTest, SingleStepHandComputed) {
  // rho = 2 -> clipped to 1: delta = 1 * (1 + 0.9 * 2 - 0.5) = 2.3.
  const auto clipped = VTrace(Col({std::log(2.0f)}), Col({0.9f}), Col({1.0f}), Col({0.5f}), Vec({2.0f}));
  EXPECT_NEAR(clipped.vs(0, 0), 2.8f, 1e-5);
  EXPECT_NEAR(clipped.pg_advantages(0, 0), 2.3f, 1e-5);
  // Unclipped: delta = 2 * 2.3.
  const auto raw = VTrace(Col({std::log(2.0f)}), Col({0.9f}), Col({1.0f}), Col({0.5f}), Vec({2.0f}), kNoClip);
  EXPECT_NEAR(raw.vs(0, 0), 5.1f, 1e-5);
  EXPECT_NEAR(raw.pg_advantages(0, 0), 4.6f, 1e-5);
}

// values [1,2,3], bootstrap 4, rewards [1,1,2], discounts 0.5, ratios [0.5, 2, 1].
struct ThreeSteps {
  ArrayTB log_rhos = Col({std::log(0.5f), std::log(2.0f), 0.0f});
  ArrayTB discounts = Col({0.5f, 0.5f, 0.5f});
  ArrayTB rewards = Col({1.0f, 1.0f, 2.0f});
  ArrayTB values = Col({1.0f, 2.0f, 3.0f});
  Eigen::ArrayXf bootstrap = Vec({4.0f});
};

TEST(VTraceTest, ThreeStepsClippedHandComputed) {
  ThreeSteps in;
  // rho = c = [0.5, 1, 1]:
  // t=2: delta = 2 + 2 - 3 = 1, vs2 = 4;  t=1: delta = 1 + 1.5 - 2 = 0.5, acc = 0.5 + 0.5*1 = 1, vs1 = 3
  // t=0: delta = 0.5 * (1 + 1 - 1) = 0.5, acc = 0.5 + 0.5*0.5*1 = 0.75, vs0 = 1.75.
  const auto r = VTrace(in.log_rhos, in.discounts, in.rewards, in.values, in.bootstrap);
  EXPECT_NEAR(r.vs(0, 0), 1.75f, 1e-5);
  EXPECT_NEAR(r.vs(1, 0), 3.0f, 1e-5);
  EXPECT_NEAR(r.vs(2, 0), 4.0f, 1e-5);
  // A0 = 0.5 * (1 + 0.5*3 - 1), A1 = 1 * (1 + 0.5*4 - 2), A2 = 1 * (2 + 0.5*4 - 3).
  EXPECT_NEAR(r.pg_advantages(0, 0), 0.75f, 1e-5);
  EXPECT_NEAR(r.pg_advantages(1, 0), 1.0f, 1e-5);
  EXPECT_NEAR(r.pg_advantages(2, 0), 1.0f, 1e-5);
}

TEST(VTraceTest, ThreeStepsUnclippedHandComputed) {
  ThreeSteps in;
  // rho = c = [0.5, 2, 1]: t=1: delta = 2 * 0.5 = 1, acc = 1 + 0.5*2*1 = 2, vs1 = 4;
  // t=0: acc = 0.5 + 0.5*0.5*2 = 1, vs0 = 2.
  const auto r = VTrace(in.log_rhos, in.discounts, in.rewards, in.values, in.bootstrap, kNoClip);
  EXPECT_NEAR(r.vs(0, 0), 2.0f, 1e-5);
  EXPECT_NEAR(r.vs(1, 0), 4.0f, 1e-5);
  EXPECT_NEAR(r.vs(2, 0), 4.0f, 1e-5);
  EXPECT_NEAR(r.pg_advantages(0, 0), 1.0f, 1e-5);  // 0.5 * (1 + 0.5*4 - 1)
  EXPECT_NEAR(r.pg_advantages(1, 0), 2.0f, 1e-5);  // 2 * (1 + 0.5*4 - 2)
  EXPECT_NEAR(r.pg_advantages(2, 0), 1.0f, 1e-5);
}

TEST(VTraceTest, PgClipIndependentOfRhoClip) {
  ThreeSteps in;
  // Only the policy-gradient weight unclipped: vs as clipped, A1 = 2 * (1 + 0.5*4 - 2) where the
  // clipped vs2 = 4.
  const auto r = VTrace(in.log_rhos, in.discounts, in.rewards, in.values, in.bootstrap,
                        VTraceClip{1.0f, 1.0f, std::nullopt});
  EXPECT_NEAR(r.vs(0, 0), 1.75f, 1e-5);
  EXPECT_NEAR(r.pg_advantages(1, 0), 2.0f, 1e-5);
}

// Random [T, B] inputs under a seed.
ArrayTB RandomTB(Rng& rng, int T, int B, double lo, double hi) {
  ArrayTB a(T, B);
  for (int t = 0; t < T; ++t)
    for (int b = 0; b < B; ++b) a(t, b) = static_cast<float>(rng.Uniform(lo, hi));
  return a;
}

TEST(VTraceTest, MatchesClosedFormSum) {
  // v_s = V(x_s) + sum_{t>=s} (prod_{i<t} gamma_i c_i) delta_t  (IMPALA eq. 1, per-step discounts).
  Rng rng(7);
  const int T = 6, B = 4;
  const ArrayTB log_rhos = RandomTB(rng, T, B, -1.5, 1.5);
  const ArrayTB discounts = RandomTB(rng, T, B, 0.0, 1.0);
  const ArrayTB rewards = RandomTB(rng, T, B, -1.0, 1.0);
  const ArrayTB values = RandomTB(rng, T, B, -2.0, 2.0);
  Eigen::ArrayXf boot(B);
  for (int b = 0; b < B; ++b) boot(b) = static_cast<float>(rng.Uniform(-2, 2));
  const float rho_bar = 1.2f, c_bar = 0.9f;
  const auto r = VTrace(log_rhos, discounts, rewards, values, boot, VTraceClip{rho_bar, c_bar, 1.0f});
  for (int b = 0; b < B; ++b) {
    for (int s = 0; s < T; ++s) {
      double sum = values(s, b);
      double weight = 1.0;
      for (int t = s; t < T; ++t) {
        const double ratio = std::exp(static_cast<double>(log_rhos(t, b)));
        const double next = t + 1 < T ? values(t + 1, b) : boot(b);
        sum += weight * std::min<double>(rho_bar, ratio) * (rewards(t, b) + discounts(t, b) * next - values(t, b));
        weight *= discounts(t, b) * std::min<double>(c_bar, ratio);
      }
      EXPECT_NEAR(r.vs(s, b), sum, 1e-4) << "s=" << s << " b=" << b;
    }
  }
}

TEST(VTraceTest, OnPolicyReducesToNStepReturns) {
  Rng rng(3);
  const int T = 5, B = 3;
  const ArrayTB zeros = ArrayTB::Zero(T, B);
  const ArrayTB discounts = ArrayTB::Constant(T, B, 0.9f);
  const ArrayTB rewards = RandomTB(rng, T, B, -1.0, 1.0);
  const ArrayTB values = RandomTB(rng, T, B, -3.0, 3.0);
  Eigen::ArrayXf boot(B);
  for (int b = 0; b < B; ++b) boot(b) = static_cast<float>(rng.Uniform(-3, 3));
  const auto clipped = VTrace(zeros, discounts, rewards, values, boot);
  const auto raw = VTrace(zeros, discounts, rewards, values, boot, kNoClip);
  for (int b = 0; b < B; ++b) {
    for (int s = 0; s < T; ++s) {
      double ret = 0.0, g = 1.0;
      for (int t = s; t < T; ++t) {
        ret += g * rewards(t, b);
        g *= 0.9;
      }
      ret += g * boot(b);  // n-step return with the bootstrap; V(x_s) drops out on-policy
      EXPECT_NEAR(clipped.vs(s, b), ret, 1e-4);
      EXPECT_NEAR(raw.vs(s, b), clipped.vs(s, b), 1e-6);
      const double next = s + 1 < T ? clipped.vs(s + 1, b) : boot(b);
      EXPECT_NEAR(clipped.pg_advantages(s, b), rewards(s, b) + 0.9 * next - values(s, b), 1e-4);
    }
  }
}

TEST(VTraceTest, ZeroDiscountAtEpisodeEndCutsBootstrap) {
  // Episode ends at t=1 (discount 0): v_0 and v_1 must not depend on V(x_2) or the bootstrap.
  ArrayTB log_rhos = Col({0.3f, -0.2f, 0.1f});
  ArrayTB discounts = Col({0.99f, 0.0f, 0.99f});
  ArrayTB rewards = Col({0.0f, 1.0f, 0.0f});
  ArrayTB values_a = Col({0.2f, 0.4f, 0.7f});
  ArrayTB values_b = Col({0.2f, 0.4f, -5.0f});
  const auto a = VTrace(log_rhos, discounts, rewards, values_a, Vec({0.5f}));
  const auto b = VTrace(log_rhos, discounts, rewards, values_b, Vec({100.0f}));
  EXPECT_FLOAT_EQ(a.vs(0, 0), b.vs(0, 0));
  EXPECT_FLOAT_EQ(a.vs(1, 0), b.vs(1, 0));
  EXPECT_FLOAT_EQ(a.pg_advantages(1, 0), b.pg_advantages(1, 0));
  // rho_1 = exp(-0.2): v_1 = V + rho_1 (1 - V) exactly, the terminal reward with no bootstrap.
  EXPECT_NEAR(a.vs(1, 0), 0.4f + std::exp(-0.2f) * (1.0f - 0.4f), 1e-6);
  EXPECT_NEAR(a.pg_advantages(1, 0), std::exp(-0.2f) * (1.0f - 0.4f), 1e-6);
  // ...while the step after the boundary does see the bootstrap.
  EXPECT_NE(a.vs(2, 0), b.vs(2, 0));
}

TEST(VTraceTest, CutBootstrapEntersTheTargetWhileTheTraceStops) {
  // An episode cut by its time limit at t=0 (discount 0 there, b_0 = 0.9 * V(x_0) = 0.36), a new
  // episode at t=1. rho_0 = 0.5, rho_1 = 2 -> 1.
  const ArrayTB log_rhos = Col({std::log(0.5f), std::log(2.0f)});
  const ArrayTB discounts = Col({0.0f, 0.9f}), rewards = Col({0.0f, 1.0f}), cut = Col({0.36f, 0.0f});
  const auto a = VTrace(log_rhos, discounts, rewards, Col({0.4f, 0.7f}), Vec({0.2f}), {}, &cut);
  // v_0 = V(x_0) + rho_0 (0 + 0.36 - 0.4) = 0.38; A_0 = 0.5 * (0.36 - 0.4) = -0.02.
  EXPECT_NEAR(a.vs(0, 0), 0.38f, 1e-6);
  EXPECT_NEAR(a.pg_advantages(0, 0), -0.02f, 1e-6);
  // v_1 = 0.7 + (1 + 0.9 * 0.2 - 0.7) = 1.18: the new episode does not see the cut.
  EXPECT_NEAR(a.vs(1, 0), 1.18f, 1e-6);
  // As a terminal step (no b_0) the target would be V + rho (0 - V) = 0.2.
  const auto terminal = VTrace(log_rhos, discounts, rewards, Col({0.4f, 0.7f}), Vec({0.2f}));
  EXPECT_NEAR(terminal.vs(0, 0), 0.2f, 1e-6);
  EXPECT_NEAR(a.vs(0, 0) - terminal.vs(0, 0), 0.5f * 0.36f, 1e-6);  // rho_0 b_0
  // Nothing of the next episode flows back across the cut.
  const auto other = VTrace(log_rhos, discounts, rewards, Col({0.4f, -3.0f}), Vec({50.0f}), {}, &cut);
  EXPECT_FLOAT_EQ(other.vs(0, 0), a.vs(0, 0));
  EXPECT_FLOAT_EQ(other.pg_advantages(0, 0), a.pg_advantages(0, 0));
}

TEST(VTraceTest, BatchColumnsAreIndependent) {
  Rng rng(11);
  const int T = 4, B = 3;
  const ArrayTB log_rhos = RandomTB(rng, T, B, -1, 1), discounts = RandomTB(rng, T, B, 0, 1);
  const ArrayTB rewards = RandomTB(rng, T, B, -1, 1), values = RandomTB(rng, T, B, -1, 1);
  Eigen::ArrayXf boot = Eigen::ArrayXf::LinSpaced(B, -1, 1);
  const auto all = VTrace(log_rhos, discounts, rewards, values, boot);
  for (int b = 0; b < B; ++b) {
    Eigen::ArrayXf one(1);
    one(0) = boot(b);
    const auto single = VTrace(log_rhos.col(b), discounts.col(b), rewards.col(b), values.col(b), one);
    for (int t = 0; t < T; ++t) {
      EXPECT_FLOAT_EQ(single.vs(t, 0), all.vs(t, b));
      EXPECT_FLOAT_EQ(single.pg_advantages(t, 0), all.pg_advantages(t, b));
    }
  }
}

}  // namespace
}  // namespace ssc::rl
