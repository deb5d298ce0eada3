#include <gtest/gtest.h>

#include <cmath>

#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

ParamStore TwoParams(float p0, float p1) {
  ParamStore s;
  s.Add("a", {1}, Init::Constant(p0));
  s.Add("b", {1}, Init::Constant(p1));
  s.Initialize(0);
  return s;
}

TEST(Optim, RmsPropMatchesHandComputedSteps) {
  ParamStore s = TwoParams(1.f, -2.f);
  RmsProp opt(s, {/*learning_rate=*/0.1f, /*decay=*/0.9f, /*epsilon=*/0.01f});
  s.grads()[0] = 0.5f;
  s.grads()[1] = -1.f;
  opt.Step(s);
  // ms = 0.1 * g^2; p -= 0.1 * g / sqrt(ms + 0.01)
  const double ms0 = 0.1 * 0.25, ms1 = 0.1 * 1.0;
  const double p0 = 1.0 - 0.1 * 0.5 / std::sqrt(ms0 + 0.01);
  const double p1 = -2.0 + 0.1 * 1.0 / std::sqrt(ms1 + 0.01);
  EXPECT_NEAR(s.values()[0], p0, 1e-6);
  EXPECT_NEAR(s.values()[1], p1, 1e-6);
  s.grads()[0] = 0.25f;
  opt.Step(s);
  const double ms0b = 0.9 * ms0 + 0.1 * 0.0625;
  EXPECT_NEAR(s.values()[0], p0 - 0.1 * 0.25 / std::sqrt(ms0b + 0.01), 1e-6);
  EXPECT_NEAR(opt.mean_square()[0], ms0b, 1e-7);
  EXPECT_EQ(opt.steps(), 2);
}

TEST(Optim, RmsPropInitialMeanSquare) {
  ParamStore s = TwoParams(0.f, 0.f);
  RmsProp opt(s, {/*learning_rate=*/1.f, /*decay=*/0.5f, /*epsilon=*/0.f + 1e-6f, /*initial_ms=*/1.f});
  s.grads()[0] = 1.f;
  opt.Step(s);
  EXPECT_NEAR(s.values()[0], -1.0 / std::sqrt(1.0 + 1e-6), 1e-6);  // ms = 0.5*1 + 0.5*1
}

TEST(Optim, AdamMatchesHandComputedSteps) {
  ParamStore s = TwoParams(1.f, 0.f);
  Adam opt(s, {/*learning_rate=*/0.01f, /*beta1=*/0.9f, /*beta2=*/0.99f, /*epsilon=*/1e-8f});
  double m = 0, v = 0, p = 1;
  const float gs[3] = {0.3f, -0.1f, 0.2f};
  for (int t = 1; t <= 3; ++t) {
    s.grads()[0] = gs[t - 1];
    s.grads()[1] = 0.f;
    opt.Step(s);
    m = 0.9 * m + 0.1 * gs[t - 1];
    v = 0.99 * v + 0.01 * gs[t - 1] * gs[t - 1];
    const double mh = m / (1 - std::pow(0.9, t)), vh = v / (1 - std::pow(0.99, t));
    p -= 0.01 * mh / (std::sqrt(vh) + 1e-8);
    EXPECT_NEAR(s.values()[0], p, 1e-6) << "step " << t;
  }
  EXPECT_EQ(s.values()[1], 0.f);  // zero gradient: no move
  // First step moves by exactly lr (bias correction).
  ParamStore s2 = TwoParams(0.f, 0.f);
  Adam opt2(s2, {/*learning_rate=*/0.01f});
  s2.grads()[0] = 123.f;
  opt2.Step(s2);
  EXPECT_NEAR(s2.values()[0], -0.01, 1e-6);
}

TEST(Optim, ClipGradNormScalesToMax) {
  std::vector<float> g = {3.f, 4.f};
  EXPECT_FLOAT_EQ(ClipGradNorm(g, 1.f), 5.f);
  EXPECT_NEAR(g[0], 0.6f, 1e-6);
  EXPECT_NEAR(g[1], 0.8f, 1e-6);
  EXPECT_NEAR(GlobalNorm(g), 1.f, 1e-6);
  std::vector<float> h = {0.3f, 0.4f};
  EXPECT_FLOAT_EQ(ClipGradNorm(h, 1.f), 0.5f);  // below the max: unchanged
  EXPECT_EQ(h, (std::vector<float>{0.3f, 0.4f}));
  std::vector<float> k = {30.f, 40.f};
  EXPECT_FLOAT_EQ(ClipGradNorm(k, 0.f), 50.f);  // disabled
  EXPECT_EQ(k[0], 30.f);
}

TEST(Optim, StateRoundTripAndSizeCheck) {
  ParamStore s = TwoParams(1.f, 2.f);
  Adam a(s, {});
  s.grads()[0] = 1.f;
  a.Step(s);
  Adam b(s, {});
  ASSERT_TRUE(b.LoadState(a.steps(), a.StateSlots()).ok());
  EXPECT_EQ(b.StateSlots(), a.StateSlots());
  EXPECT_EQ(b.steps(), 1);
  EXPECT_FALSE(b.LoadState(1, std::vector<float>(3)).ok());
  EXPECT_EQ(b.StateSlots(), a.StateSlots());
}

}  // namespace
}  // namespace ssc::nn
