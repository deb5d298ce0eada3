#include "common/models/solver_net.h"

#include <gtest/gtest.h>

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

TEST(SolverNetConfigTest, FromConfigReadsSolverKeys) {
  Config config;
  ASSERT_TRUE(config.Set("solver.channels", "4,8").ok());
  ASSERT_TRUE(config.Set("solver.lstm", "32").ok());
  auto c = SolverNetConfig::FromConfig(config, 22, 22, 3, 4, 4);
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->channels, (std::vector<int>{4, 8}));
  EXPECT_EQ(c->lstm, 32);
  EXPECT_EQ(c->torso, 256);
  EXPECT_EQ(c->state_size(), 64);
}

TEST(SolverNetConfigTest, BadSizeIsAnErrorNamingTheKey) {
  Config config;
  ASSERT_TRUE(config.Set("solver.torso", "0").ok());
  auto c = SolverNetConfig::FromConfig(config, 22, 22, 3, 4, 4);
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("solver.torso"), std::string::npos) << c.status().message();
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
