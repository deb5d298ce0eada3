#include "common/models/solver_net.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "tests/unit/models/alloc_counter.h"
#include "tests/unit/models/grad_check.h"

namespace ssc::models {
namespace {

using testing::CoordsPerEntry;
using testing::ExpectGradientsMatch;
using testing::RandomVector;
using testing::WeightedSum;

// The tiny net of the tests: channels 2,2,2 on 8x8x3, lstm 8.
SolverNetConfig TinyConfig() {
  SolverNetConfig c = SolverNetConfig::Paper(/*height=*/8, /*width=*/8, /*channels_in=*/3, /*num_actions=*/5,
                                             /*goal_dim=*/3);
  c.channels = {2, 2, 2};
  c.blocks = 1;
  c.torso = 6;
  c.goal_embed = 4;
  c.lstm = 8;
  c.policy_hidden = 5;
  c.value_hidden = 6;
  return c;
}

struct UnrollData {
  int t1, batch;
  std::vector<uint8_t> obs;
  std::vector<float> goals, state;
  std::vector<uint8_t> starts;
};

UnrollData MakeData(const SolverNetConfig& c, int t1, int batch, uint64_t seed) {
  Rng rng(seed);
  UnrollData d{t1, batch, {}, {}, {}, {}};
  d.obs.resize(static_cast<size_t>(t1 * batch) * static_cast<size_t>(c.height * c.width * c.channels_in));
  for (uint8_t& p : d.obs) p = static_cast<uint8_t>(rng.UniformInt(256));
  d.goals = RandomVector(static_cast<size_t>(t1 * batch * c.goal_dim), rng);
  d.state = RandomVector(static_cast<size_t>(batch * c.state_size()), rng, -0.5, 0.5);
  d.starts.assign(static_cast<size_t>(t1 * batch), 0);
  d.starts[0] = 1;                                     // column 0 starts at t = 0
  if (t1 > 2) d.starts[static_cast<size_t>(2 * batch + batch - 1)] = 1;  // last column restarts at t = 2
  return d;
}

constexpr float kLow4[] = {0.f, 0.f, 0.f, 0.f};
constexpr float kHigh4[] = {1.f, 1.f, 1.f, 1.f};

TEST(SolverNetConfigTest, FromConfigReadsSolverKeys) {
  Config config;
  ASSERT_TRUE(config.Set("solver.channels", "4,8").ok());
  ASSERT_TRUE(config.Set("solver.lstm", "32").ok());
  auto c = SolverNetConfig::FromConfig(config, 22, 22, 3, 4, 4, kLow4, kHigh4);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->channels, (std::vector<int>{4, 8}));
  EXPECT_EQ(c->lstm, 32);
  EXPECT_EQ(c->torso, 256);
  EXPECT_EQ(c->state_size(), 64);
}

TEST(SolverNetConfigTest, BadSizeIsAnErrorNamingTheKey) {
  Config config;
  const Status set = config.Set("solver.torso", "0");  // refused by the schema's range
  ASSERT_FALSE(set.ok());
  EXPECT_NE(set.message().find("solver.torso"), std::string::npos) << set.message();
  SolverNetConfig c = SolverNetConfig::Paper(22, 22, 3, 4, 4);
  c.torso = 0;  // a struct built in code is validated too
  const Status v = c.Validate();
  ASSERT_FALSE(v.ok());
  EXPECT_NE(v.message().find("solver.torso"), std::string::npos) << v.message();
}

TEST(SolverNetTest, PaperSizesParameterCount) {
  nn::ParamStore store;
  SolverNet net(SolverNetConfig::Paper(72, 96, 3, 45, 6), store);
  EXPECT_EQ(net.torso().flat_size(), 32 * 9 * 12);
  // LSTM: (256 + 64 + 256) x 1024 weights + 1024 biases.
  const int lstm_w = store.Find("solver/lstm/w");
  ASSERT_GE(lstm_w, 0);
  EXPECT_EQ(store.entry(lstm_w).shape, (nn::Shape{576, 1024}));
}

TEST(SolverNetTest, GradientsMatchFiniteDifferences) {
  const SolverNetConfig c = TinyConfig();
  nn::ParamStore store;
  SolverNet net(c, store);
  store.Initialize(3);
  const UnrollData d = MakeData(c, /*t1=*/4, /*batch=*/2, /*seed=*/5);
  std::vector<float> goals = d.goals;
  nn::Graph g;
  // Loss over every output: logits, values and the final LSTM state.
  auto build = [&](bool grad) {
    g.Reset();
    g.SetGradEnabled(grad);
    const nn::Tensor goal_var = g.Variable({d.t1 * d.batch, c.goal_dim}, goals);
    const auto out = net.Unroll(g, d.t1, d.batch, d.obs, goal_var, d.starts, d.state);
    const nn::Tensor loss = WeightedSum(g, out.logits, 1) + WeightedSum(g, out.values, 2) +
                            WeightedSum(g, out.final_state, 3);
    return std::pair{loss, goal_var};
  };
  auto eval = [&] {
    const double l = build(false).first.item();
    g.SetGradEnabled(true);
    return l;
  };
  store.ZeroGrad();
  const auto [loss, goal_var] = build(true);
  g.Backward(loss);
  const std::vector<float> param_grad(store.grads().begin(), store.grads().end());
  const std::vector<float> goal_grad(goal_var.grad(), goal_var.grad() + goals.size());
  ExpectGradientsMatch("solver params", store.values(), param_grad, eval, CoordsPerEntry(store, 2, 7));
  ExpectGradientsMatch("solver goal input", goals, goal_grad, eval);
}

TEST(SolverNetTest, StepEqualsUnrollSlices) {
  const SolverNetConfig c = TinyConfig();
  nn::ParamStore store;
  SolverNet net(c, store);
  store.Initialize(9);
  const int t1 = 5, batch = 3;
  const UnrollData d = MakeData(c, t1, batch, 21);
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const auto out = net.Unroll(g, t1, batch, d.obs, d.goals, d.starts, d.state);

  std::vector<float> state = d.state, logits(static_cast<size_t>(batch * c.num_actions)), value(batch);
  const size_t frame = static_cast<size_t>(net.frame_size());
  for (int t = 0; t < t1; ++t) {
    const size_t row = static_cast<size_t>(t * batch);
    net.Step(batch, std::span(d.obs).subspan(row * frame, batch * frame),
             std::span(d.goals).subspan(row * c.goal_dim, batch * c.goal_dim), state,
             std::span(d.starts).subspan(row, batch), logits, value, state);
    for (int b = 0; b < batch; ++b) {
      for (int a = 0; a < c.num_actions; ++a)
        EXPECT_NEAR(logits[static_cast<size_t>(b * c.num_actions + a)],
                    out.logits.data()[(row + b) * c.num_actions + a], 1e-5)
            << "t " << t << " b " << b << " a " << a;
      EXPECT_NEAR(value[static_cast<size_t>(b)], out.values.data()[row + b], 1e-5) << "t " << t << " b " << b;
    }
  }
  for (size_t i = 0; i < state.size(); ++i) EXPECT_NEAR(state[i], out.final_state.data()[i], 1e-5) << i;
}

TEST(SolverNetTest, EpisodeStartZeroesTheState) {
  const SolverNetConfig c = TinyConfig();
  nn::ParamStore store;
  SolverNet net(c, store);
  store.Initialize(4);
  const int batch = 2;
  const UnrollData d = MakeData(c, 1, batch, 8);
  const std::vector<float> zeros(d.state.size(), 0.f);
  auto run = [&](std::span<const float> state, std::vector<uint8_t> starts) {
    std::vector<float> logits(static_cast<size_t>(batch * c.num_actions)), value(batch), out(state.size());
    net.Step(batch, d.obs, d.goals, state, starts, logits, value, out);
    logits.insert(logits.end(), out.begin(), out.end());
    return logits;
  };
  // Env 0 starts an episode: its outputs are those of a zero state; env 1 keeps its state.
  const auto reset = run(d.state, {1, 0});
  const auto from_zero = run(zeros, {0, 0});
  const auto carried = run(d.state, {0, 0});
  const size_t a = static_cast<size_t>(c.num_actions);
  for (size_t i = 0; i < a; ++i) {
    EXPECT_EQ(reset[i], from_zero[i]);           // env 0 logits: as from zero
    EXPECT_EQ(reset[a + i], carried[a + i]);     // env 1 logits: its carried state
  }
  bool state_matters = false;
  for (size_t i = 0; i < a; ++i) state_matters = state_matters || carried[i] != from_zero[i];
  EXPECT_TRUE(state_matters) << "the LSTM state does not affect the logits";
  // Same in the unroll: a start flag at t = 0 ignores the initial state.
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const auto u = net.Unroll(g, 1, batch, d.obs, d.goals, std::vector<uint8_t>{1, 0}, d.state);
  for (size_t i = 0; i < a; ++i) EXPECT_NEAR(u.logits.data()[i], from_zero[i], 1e-6);
}

// Goals are mapped from [goal_low, goal_high] to [-1, 1] before the embedding: a net whose
// bounds are shifted and scaled, fed goals shifted and scaled alike, computes the same outputs
// (Step and Unroll) as the net with bounds [-1, 1]; the same parameters (the layout does not
// depend on the bounds) fed the raw goals compute different ones.
TEST(SolverNetTest, GoalsAreNormalisedToTheirBounds) {
  const SolverNetConfig unit = TinyConfig();  // bounds [-1, 1]: the identity
  SolverNetConfig shifted = unit;
  shifted.goal_low = {0.f, 10.f, -4.f};
  shifted.goal_high = {16.f, 12.f, 4.f};
  nn::ParamStore store_unit, store_shifted;
  SolverNet net_unit(unit, store_unit);
  SolverNet net_shifted(shifted, store_shifted);
  ASSERT_EQ(store_unit.layout_hash(), store_shifted.layout_hash());
  store_unit.Initialize(6);
  store_shifted.Initialize(6);
  ASSERT_TRUE(std::equal(store_unit.values().begin(), store_unit.values().end(), store_shifted.values().begin()));

  const int t1 = 3, batch = 2;
  UnrollData d = MakeData(unit, t1, batch, 17);  // goals in [-1, 1]
  d.goals[0] = -1.f;                             // a goal at low and one at high
  d.goals[1] = 1.f;
  std::vector<float> raw = d.goals;  // the same goals in the shifted bounds
  for (size_t i = 0; i < raw.size(); ++i) {
    const size_t k = i % 3;
    raw[i] = shifted.goal_low[k] + (d.goals[i] + 1.f) * 0.5f * (shifted.goal_high[k] - shifted.goal_low[k]);
  }
  nn::Graph g1, g2, g3;
  nn::NoGradGuard n1(g1), n2(g2), n3(g3);
  const auto a = net_unit.Unroll(g1, t1, batch, d.obs, d.goals, d.starts, d.state);
  const auto b = net_shifted.Unroll(g2, t1, batch, d.obs, raw, d.starts, d.state);
  const auto unnormalised = net_unit.Unroll(g3, t1, batch, d.obs, raw, d.starts, d.state);
  const int64_t n = a.logits.size();
  double max_diff = 0;
  for (int64_t i = 0; i < n; ++i) {
    EXPECT_NEAR(a.logits.data()[i], b.logits.data()[i], 1e-5) << i;
    max_diff = std::max(max_diff, double{std::abs(a.logits.data()[i] - unnormalised.logits.data()[i])});
  }
  for (int64_t i = 0; i < a.values.size(); ++i) EXPECT_NEAR(a.values.data()[i], b.values.data()[i], 1e-5);
  EXPECT_GT(max_diff, 1e-4) << "raw goals outside [-1, 1] gave the same logits: the goal does not matter";

  // Step: the first time step of both nets.
  std::vector<float> s1(d.state.begin(), d.state.end()), s2 = s1;
  std::vector<float> l1(static_cast<size_t>(batch * unit.num_actions)), l2 = l1, v1(batch), v2(batch);
  const size_t frame = static_cast<size_t>(net_unit.frame_size());
  const auto obs = std::span(d.obs).first(batch * frame);
  const auto starts = std::span(d.starts).first(batch);
  net_unit.Step(batch, obs, std::span(d.goals).first(batch * 3), s1, starts, l1, v1, s1);
  net_shifted.Step(batch, obs, std::span(raw).first(batch * 3), s2, starts, l2, v2, s2);
  for (size_t i = 0; i < l1.size(); ++i) EXPECT_NEAR(l1[i], l2[i], 1e-5) << i;
  for (size_t i = 0; i < v1.size(); ++i) EXPECT_NEAR(v1[i], v2[i], 1e-5) << i;
  for (size_t i = 0; i < l1.size(); ++i) EXPECT_NEAR(l1[i], a.logits.data()[i], 1e-5) << i;
}

TEST(SolverNetConfigTest, BadGoalBoundsAreAnError) {
  Config config;
  const float low[] = {0.f, 5.f}, high[] = {16.f, 5.f};
  auto c = SolverNetConfig::FromConfig(config, 22, 22, 3, 4, 2, low, high);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("dimension 1"), std::string::npos) << c.status().message();
  auto wrong_size = SolverNetConfig::FromConfig(config, 22, 22, 3, 4, 3, low, high);
  ASSERT_FALSE(wrong_size.ok());
  EXPECT_NE(wrong_size.status().message().find("goal dimension 3"), std::string::npos) << wrong_size.status().message();
}

// The tiny net keeps every Eigen product under Eigen's stack-allocation limit, so this checks
// the models' own path (graph, arena, state copies); at paper sizes Eigen's GEMM packing
// buffers still come from the heap (see SolverNet::Step).
TEST(SolverNetTest, StepDoesNotAllocateAfterWarmUp) {
  const SolverNetConfig c = TinyConfig();
  nn::ParamStore store;
  SolverNet net(c, store);
  store.Initialize(1);
  const int batch = 4;
  const UnrollData d = MakeData(c, 1, batch, 2);
  std::vector<float> state = d.state, logits(static_cast<size_t>(batch * c.num_actions)), value(batch);
  for (int i = 0; i < 2; ++i) net.Step(batch, d.obs, d.goals, state, d.starts, logits, value, state);
  // The counter sees allocations at all (malloc is interposed in this binary).
  const int64_t probe = testing::AllocationCount();
  { auto* p = new std::vector<float>(100); delete p; }
  ASSERT_GT(testing::AllocationCount(), probe);
  const int64_t before = testing::AllocationCount();
  for (int i = 0; i < 3; ++i) net.Step(batch, d.obs, d.goals, state, d.starts, logits, value, state);
  EXPECT_EQ(testing::AllocationCount() - before, 0);
}

}  // namespace
}  // namespace ssc::models
