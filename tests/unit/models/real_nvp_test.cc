#include "common/models/real_nvp.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "common/models/extra_ops.h"
#include "tests/unit/models/grad_check.h"

namespace ssc::models {
namespace {

using testing::CoordsPerEntry;
using testing::ExpectGradientsMatch;
using testing::RandomVector;
using testing::WeightedSum;

RealNvpConfig FlowConfig(int d, int feature_dim = 0, int hidden = 16) {
  RealNvpConfig c;
  c.goal_dim = d;
  for (int i = 0; i < d; ++i) {
    c.low.push_back(-1.f - 0.5f * static_cast<float>(i));
    c.high.push_back(2.f + 0.25f * static_cast<float>(i));
  }
  c.feature_dim = feature_dim;
  c.hidden = hidden;
  return c;
}

// A flow that is far from the identity: initialised, then every parameter jittered.
void Randomize(nn::ParamStore& store, uint64_t seed, double jitter) {
  store.Initialize(seed);
  Rng rng(seed + 100);
  for (float& v : store.values()) v += static_cast<float>(jitter * rng.Normal());
}

std::vector<float> Normals(size_t n, Rng& rng) {
  std::vector<float> v(n);
  for (float& x : v) x = static_cast<float>(rng.Normal());
  return v;
}

TEST(RealNvpConfigTest, ValidatesBoundsAndDimension) {
  RealNvpConfig c = FlowConfig(2);
  EXPECT_TRUE(c.Validate().ok());
  c.high[1] = c.low[1];
  EXPECT_FALSE(c.Validate().ok());
  RealNvpConfig nine = FlowConfig(2);
  nine.goal_dim = 9;
  EXPECT_FALSE(nine.Validate().ok());
  Config config;
  ASSERT_TRUE(config.Set("setter.hidden", "128").ok());
  auto fc = RealNvpConfig::FromConfig(config, {0.f, 0.f}, {1.f, 1.f}, 0);
  ASSERT_TRUE(fc.ok()) << fc.status().message();
  EXPECT_EQ(fc->hidden, 128);
  EXPECT_EQ(fc->blocks, 3);
}

TEST(RealNvpTest, CouplingCountPerDimension) {
  for (auto [d, expected] : {std::pair{1, 3}, {2, 9}, {5, 9}}) {
    nn::ParamStore store;
    RealNvp flow(FlowConfig(d), store);
    EXPECT_EQ(flow.num_couplings(), expected) << "d = " << d;
  }
}

class RealNvpDimTest : public ::testing::TestWithParam<int> {};

TEST_P(RealNvpDimTest, InverseUndoesGenerate) {
  const int d = GetParam();
  for (int features : {0, 3}) {
    nn::ParamStore store;
    RealNvp flow(FlowConfig(d, features, 16), store);
    // Jitter 0.15: far from the identity yet well conditioned in float32 (at 0.3 and d = 8
    // some random flows amplify round-off past 1e-5).
    Randomize(store, 10 + d, 0.15);
    Rng rng(d);
    const int n = 64;
    nn::Graph g;
    nn::NoGradGuard no_grad(g);
    const nn::Tensor z = g.Constant({n, d}, Normals(static_cast<size_t>(n * d), rng));
    const nn::Tensor f = g.Constant({n, 1}, RandomVector(n, rng, 0.02, 0.98));
    const nn::Tensor feat = features ? g.Constant({n, features}, RandomVector(static_cast<size_t>(n * features), rng))
                                     : nn::Tensor();
    const auto fwd = flow.Generate(g, z, f, feat);
    const auto inv = flow.Invert(g, fwd.value, f, feat);
    for (int i = 0; i < n * d; ++i) {
      const float lo = flow.config().low[static_cast<size_t>(i % d)], hi = flow.config().high[static_cast<size_t>(i % d)];
      EXPECT_GT(fwd.value.data()[i], lo);
      EXPECT_LT(fwd.value.data()[i], hi);
      EXPECT_NEAR(inv.value.data()[i], z.data()[i], 1e-5) << "d " << d << " features " << features << " i " << i;
    }
    for (int i = 0; i < n; ++i) EXPECT_NEAR(inv.log_prob.data()[i], fwd.log_prob.data()[i], 1e-3) << i;
  }
}

// log p(g | f) = log N(z) - log |det dS/dz|, with the Jacobian from central differences.
TEST_P(RealNvpDimTest, LogProbMatchesNumericalJacobian) {
  const int d = GetParam();
  {
    nn::ParamStore store;
    RealNvp flow(FlowConfig(d, 2, 16), store);
    Randomize(store, 20 + d, 0.15);
    Rng rng(100 + d);
    nn::Graph g;
    nn::NoGradGuard no_grad(g);
    for (int trial = 0; trial < 4; ++trial) {
      const std::vector<float> z0 = Normals(static_cast<size_t>(d), rng);
      const std::vector<float> f = {static_cast<float>(rng.Uniform(0.05, 0.95))};
      const std::vector<float> feat = RandomVector(2, rng);
      auto goal_of = [&](const std::vector<float>& z) {
        g.Reset();
        const auto out = flow.Generate(g, g.Constant({1, d}, z), g.Constant({1, 1}, f), g.Constant({1, 2}, feat));
        return std::pair{Eigen::VectorXd(Eigen::Map<const Eigen::VectorXf>(out.value.data(), d).cast<double>()),
                         static_cast<double>(out.log_prob.item())};
      };
      const double log_prob = goal_of(z0).second;
      Eigen::MatrixXd jac(d, d);
      const float h = 3e-3f;
      for (int j = 0; j < d; ++j) {
        std::vector<float> zp = z0, zm = z0;
        zp[static_cast<size_t>(j)] += h;
        zm[static_cast<size_t>(j)] -= h;
        const double step = static_cast<double>(zp[static_cast<size_t>(j)]) - zm[static_cast<size_t>(j)];
        jac.col(j) = (goal_of(zp).first - goal_of(zm).first) / step;
      }
      double base = -0.5 * d * std::log(2 * M_PI);
      for (float v : z0) base -= 0.5 * static_cast<double>(v) * v;
      const double log_det = std::log(std::abs(jac.determinant()));
      EXPECT_NEAR(log_prob, base - log_det, 5e-3) << "d " << d << " trial " << trial;
    }
  }
}

// Gradients of Generate and Invert at every goal dimension with one highway layer per
// coupling network, and at the paper's three layers for d <= 4 (at d = 8 with three layers
// float round-off of the loss reaches 3e-4 on single coordinates, above the check's 2e-4).
void CheckFlowGradients(int d, int highway_layers) {
  const int features = 2, n = 3;
  nn::ParamStore store;
  RealNvpConfig config = FlowConfig(d, features, /*hidden=*/6);
  config.highway_layers = highway_layers;
  RealNvp flow(config, store);
  Randomize(store, 30 + d, 0.2);
  Rng rng(200 + d);
  std::vector<float> z = Normals(static_cast<size_t>(n * d), rng);
  std::vector<float> f = RandomVector(n, rng, 0.1, 0.9);
  std::vector<float> feat = RandomVector(static_cast<size_t>(n * features), rng);
  // Goals strictly inside the box, for the inverse direction.
  std::vector<float> goal(static_cast<size_t>(n * d));
  for (int i = 0; i < n * d; ++i) {
    const float lo = flow.config().low[static_cast<size_t>(i % d)], hi = flow.config().high[static_cast<size_t>(i % d)];
    goal[static_cast<size_t>(i)] = lo + (hi - lo) * static_cast<float>(rng.Uniform(0.2, 0.8));
  }
  nn::Graph g;
  struct Vars { nn::Tensor z, f, feat, goal; };
  // Both directions in one loss: the setter's feasibility/coverage use Generate (goal and
  // log-prob), validity uses Invert (log-prob).
  auto build = [&](bool grad, Vars* vars) {
    g.Reset();
    g.SetGradEnabled(grad);
    Vars v{g.Variable({n, d}, z), g.Variable({n, 1}, f), g.Variable({n, features}, feat), g.Variable({n, d}, goal)};
    const auto fwd = flow.Generate(g, v.z, v.f, v.feat);
    const auto inv = flow.Invert(g, v.goal, v.f, v.feat);
    const nn::Tensor loss = WeightedSum(g, fwd.value, 1) + WeightedSum(g, fwd.log_prob, 2) +
                            WeightedSum(g, inv.log_prob, 3) + WeightedSum(g, inv.value, 4);
    if (vars) *vars = v;
    return loss;
  };
  auto eval = [&] {
    const double l = build(false, nullptr).item();
    g.SetGradEnabled(true);
    return l;
  };
  store.ZeroGrad();
  Vars v;
  g.Backward(build(true, &v));
  auto grad_of = [](nn::Tensor t) { return std::vector<float>(t.grad(), t.grad() + t.size()); };
  // The flow is smooth everywhere (no relu, the clamp inactive inside the box): no kink
  // skipping, and a larger step keeps float round-off small against the difference.
  const testing::GradCheckOptions smooth{.eps = 1e-2, .kinks = false};
  const std::vector<float> gp(store.grads().begin(), store.grads().end());
  const auto gz = grad_of(v.z), gf = grad_of(v.f), gfeat = grad_of(v.feat), ggoal = grad_of(v.goal);
  ExpectGradientsMatch("flow params", store.values(), gp, eval, CoordsPerEntry(store, 1, 5), smooth);
  ExpectGradientsMatch("flow z", z, gz, eval, {}, smooth);
  ExpectGradientsMatch("flow f", f, gf, eval, {}, smooth);
  ExpectGradientsMatch("flow features", feat, gfeat, eval, {}, smooth);
  ExpectGradientsMatch("flow goal", goal, ggoal, eval, {}, smooth);
}

TEST_P(RealNvpDimTest, GradientsMatchFiniteDifferences) {
  const int d = GetParam();
  CheckFlowGradients(d, 1);
  if (d <= 4) CheckFlowGradients(d, 3);
}

INSTANTIATE_TEST_SUITE_P(Dims, RealNvpDimTest, ::testing::Values(1, 2, 4, 8));

// The density over the goal box integrates to 1: midpoint rule in t in (-1, 1)^d with
// g = mid + half * sin(pi/2 t) per dimension, which puts more points near the bounds where
// the atan squashing piles up mass (Jacobian half * pi/2 * cos(pi/2 t)).
double IntegrateDensity(const RealNvp& flow, int cells_per_dim) {
  const int d = flow.config().goal_dim;
  int64_t n = 1;
  for (int i = 0; i < d; ++i) n *= cells_per_dim;
  std::vector<float> goals(static_cast<size_t>(n * d));
  std::vector<double> weight(static_cast<size_t>(n), 1.0);
  const double dt = 2.0 / cells_per_dim;
  for (int64_t k = 0; k < n; ++k) {
    int64_t r = k;
    for (int i = 0; i < d; ++i) {
      const double lo = flow.config().low[static_cast<size_t>(i)], hi = flow.config().high[static_cast<size_t>(i)];
      const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
      const double t = -1.0 + dt * (static_cast<double>(r % cells_per_dim) + 0.5);
      goals[static_cast<size_t>(k * d + i)] = static_cast<float>(mid + half * std::sin(M_PI / 2 * t));
      weight[static_cast<size_t>(k)] *= half * M_PI / 2 * std::cos(M_PI / 2 * t) * dt;
      r /= cells_per_dim;
    }
  }
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const auto out = flow.Invert(g, g.Constant({n, d}, goals), g.Full({n, 1}, 0.3f));
  double total = 0;
  for (int64_t k = 0; k < n; ++k)
    total += std::exp(static_cast<double>(out.log_prob.data()[k])) * weight[static_cast<size_t>(k)];
  return total;
}

TEST(RealNvpTest, DensityIntegratesToOne1D) {
  nn::ParamStore store;
  RealNvp flow(FlowConfig(1), store);
  Randomize(store, 41, 0.3);
  EXPECT_NEAR(IntegrateDensity(flow, 2000), 1.0, 0.01);
}

TEST(RealNvpTest, DensityIntegratesToOne2D) {
  nn::ParamStore store;
  RealNvp flow(FlowConfig(2), store);
  Randomize(store, 42, 0.3);
  EXPECT_NEAR(IntegrateDensity(flow, 200), 1.0, 0.01);
}

// An initial flow (near the identity, x ~ N(0, 1)) puts none of 4000 samples in the outer
// eighth of each coordinate's half-range: (2/pi) atan(x) reaches it only for |x| > 5.03, where
// the Gaussian tail is 5e-7 (why coverage has work to do near the walls).
TEST(RealNvpTest, InitialFlowLeavesTheWallsEmpty) {
  nn::ParamStore store;
  RealNvp flow(FlowConfig(1, 0, 16), store);
  store.Initialize(44);
  Rng rng(45);
  const int n = 4000;
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const auto out = flow.Generate(g, g.Constant({n, 1}, Normals(n, rng)), g.Constant({n, 1}, RandomVector(n, rng, 0.02, 0.98)));
  const float lo = flow.config().low[0], hi = flow.config().high[0], mid = 0.5f * (lo + hi), half = 0.5f * (hi - lo);
  int wall = 0;
  for (int i = 0; i < n; ++i) wall += std::abs(out.value.data()[i] - mid) > 0.875f * half;
  EXPECT_EQ(wall, 0);
}

TEST(ExtraOpsTest, TanGradient) {
  std::vector<float> x = {-1.2f, -0.3f, 0.f, 0.7f, 1.3f};
  nn::Graph g;
  auto build = [&](nn::Tensor* var, nn::Tensor* y) {
    g.Reset();
    *var = g.Variable({5}, x);
    *y = Tan(*var);
    return WeightedSum(g, *y, 3);
  };
  nn::Tensor var, y;
  const nn::Tensor loss = build(&var, &y);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y.data()[i], std::tan(x[i]), 1e-6);
  g.Backward(loss);
  const std::vector<float> grad(var.grad(), var.grad() + x.size());
  ExpectGradientsMatch("tan", x, grad, [&] {
    nn::Tensor a, b;
    return static_cast<double>(build(&a, &b).item());
  }, {}, {.eps = 1e-3});
}

}  // namespace
}  // namespace ssc::models

namespace ssc::models {
namespace {

// Maximum likelihood through Invert (the validity loss) moves the flow onto the data: the
// negative log-likelihood falls and goals generated at a fixed f land near the data.
TEST(RealNvpTest, FitsAGoalClusterByMaximumLikelihood) {
  RealNvpConfig c;
  c.goal_dim = 2;
  c.low = {0.f, 0.f};
  c.high = {1.f, 1.f};
  c.hidden = 16;
  nn::ParamStore store;
  RealNvp flow(c, store);
  store.Initialize(3);
  nn::Adam adam(store, {/*learning_rate=*/3e-3f});
  Rng rng(4);
  const int n = 128;
  std::vector<float> data(2 * n), f(n);
  for (int i = 0; i < n; ++i) {
    data[static_cast<size_t>(2 * i)] = static_cast<float>(0.75 + 0.04 * rng.Normal());
    data[static_cast<size_t>(2 * i + 1)] = static_cast<float>(0.25 + 0.04 * rng.Normal());
    f[static_cast<size_t>(i)] = static_cast<float>(rng.Uniform(0.05, 0.95));
  }
  nn::Graph g;
  double first = 0, last = 0;
  for (int step = 0; step < 300; ++step) {
    g.Reset();
    const auto inv = flow.Invert(g, g.Constant({n, 2}, data), g.Constant({n, 1}, f));
    const nn::Tensor nll = -nn::Mean(inv.log_prob);
    (step == 0 ? first : last) = nll.item();
    store.ZeroGrad();
    g.Backward(nll);
    adam.Step(store);
  }
  EXPECT_LT(last, first - 2.0) << "NLL " << first << " -> " << last;
  g.Reset();
  nn::NoGradGuard no_grad(g);
  const auto gen = flow.Generate(g, g.Constant({n, 2}, Normals(2 * n, rng)), g.Full({n, 1}, 0.5f));
  double mx = 0, my = 0;
  for (int i = 0; i < n; ++i) {
    mx += gen.value.data()[2 * i] / n;
    my += gen.value.data()[2 * i + 1] / n;
  }
  EXPECT_NEAR(mx, 0.75, 0.05);
  EXPECT_NEAR(my, 0.25, 0.05);
}

}  // namespace
}  // namespace ssc::models

namespace ssc::models {
namespace {

// Goals exactly on every bound of the box and slightly outside it (validity noise pushes
// achieved goals out) keep a finite, moderate log-density: Invert clamps them to edge_margin
// of the half-range inside the box. Measured at initialisation: -log p ~ 2.0e3 per clamped
// coordinate with edge_margin 0.01 (it was ~2e11 with the former 1e-6 clamp).
TEST(RealNvpTest, GoalsOnAndOutsideTheBoundsHaveModerateLogDensity) {
  nn::ParamStore store;
  RealNvpConfig c = FlowConfig(2);
  RealNvp flow(c, store);
  store.Initialize(7);
  std::vector<float> goals;
  std::vector<int> clamped;
  for (int a = 0; a < 5; ++a)
    for (int b = 0; b < 5; ++b) {
      int k = 0;
      for (int i : {a, b}) {
        const size_t dim = goals.size() % 2;
        const float lo = c.low[dim], hi = c.high[dim], range = hi - lo;
        const float v[5] = {lo, hi, lo - 0.01f * range, hi + 0.01f * range, 0.5f * (lo + hi)};
        goals.push_back(v[i]);
        k += i < 4;
      }
      clamped.push_back(k);
    }
  const int64_t n = static_cast<int64_t>(clamped.size());
  nn::Graph g;
  const nn::Tensor goal = g.Variable({n, 2}, goals);
  const auto inv = flow.Invert(g, goal, g.Full({n, 1}, 0.5f));
  store.ZeroGrad();
  g.Backward(-nn::Mean(inv.log_prob));
  for (int64_t i = 0; i < n; ++i) {
    const float nll = -inv.log_prob.data()[i];
    ASSERT_TRUE(std::isfinite(nll)) << i;
    EXPECT_LT(nll, 2100.f * static_cast<float>(clamped[static_cast<size_t>(i)]) + 10.f) << "goal " << i;
  }
  for (float v : store.grads()) ASSERT_TRUE(std::isfinite(v));
  // A goal on a bound and one outside it are the same clamped point.
  g.Reset();
  nn::NoGradGuard no_grad(g);
  const float lo = c.low[0], hi = c.high[0], mid1 = 0.5f * (c.low[1] + c.high[1]);
  const float margin = c.edge_margin * 0.5f * (hi - lo);
  const std::vector<float> same = {hi, mid1, hi + 1.f, mid1, hi - margin, mid1};
  const auto out = flow.Invert(g, g.Constant({3, 2}, same), g.Full({3, 1}, 0.5f));
  EXPECT_EQ(out.log_prob.data()[0], out.log_prob.data()[1]);
  EXPECT_NEAR(out.log_prob.data()[0], out.log_prob.data()[2], 1e-2f * std::abs(out.log_prob.data()[2]));
}

// Inside the clamp, Generate and Invert stay exact inverses: latents whose goals land within
// the last 2% of the half-range (but inside the clamp) round-trip.
TEST(RealNvpTest, InverseIsExactUpToTheEdgeMargin) {
  nn::ParamStore store;
  RealNvpConfig c = FlowConfig(1);
  c.edge_margin = 0.01f;
  RealNvp flow(c, store);
  store.Initialize(8);
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  // Near-identity flow at init: x ~ z, y = (2/pi) atan(z); |z| = 30 gives |y| = 0.979.
  const std::vector<float> z = {-30.f, -10.f, 10.f, 30.f};
  const auto fwd = flow.Generate(g, g.Constant({4, 1}, z), g.Full({4, 1}, 0.5f));
  const auto inv = flow.Invert(g, fwd.value, g.Full({4, 1}, 0.5f));
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(inv.value.data()[i], z[static_cast<size_t>(i)], 2e-3f * std::abs(z[static_cast<size_t>(i)])) << i;
    EXPECT_NEAR(inv.log_prob.data()[i], fwd.log_prob.data()[i], 1e-3f * std::abs(fwd.log_prob.data()[i])) << i;
  }
}

}  // namespace
}  // namespace ssc::models
