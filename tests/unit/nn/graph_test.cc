#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

// A small network using the ops of the solver: conv, pool, residual, linear, LSTM,
// policy/value heads.
struct TinyNet {
  explicit TinyNet(ParamStore& s) {
    conv_w = s.Add("conv/w", {27, 4});
    conv_b = s.Add("conv/b", {4}, Init::Zeros());
    res_w = s.Add("res/w", {36, 4});
    res_b = s.Add("res/b", {4}, Init::Zeros());
    fc_w = s.Add("fc/w", {3 * 3 * 4, 8});
    fc_b = s.Add("fc/b", {8}, Init::Zeros());
    lstm_w = s.Add("lstm/w", {8 + 6, 24}, Init::GlorotUniform());
    lstm_b = s.Add("lstm/b", {24}, Init::LstmBias());
    pi_w = s.Add("pi/w", {6, 3});
    pi_b = s.Add("pi/b", {3}, Init::Zeros());
  }
  // obs [T*B, 6, 6, 3] -> loss.
  Tensor Loss(Graph& g, ParamStore& s, Tensor obs, int t_len, int batch, std::span<const int32_t> actions) {
    Tensor x = MaxPool3x3s2(Conv2d3x3(obs, g.Param(s, conv_w), g.Param(s, conv_b)));
    x = x + Conv2d3x3(Relu(x), g.Param(s, res_w), g.Param(s, res_b));
    x = Relu(Linear(Reshape(x, {t_len * batch, 36}), g.Param(s, fc_w), g.Param(s, fc_b)));
    LstmState st{g.Full({batch, 6}, 0.f), g.Full({batch, 6}, 0.f)};
    std::vector<Tensor> outs;
    for (int t = 0; t < t_len; ++t) {
      st = LstmCell(Slice(x, 0, t * batch, batch), st, g.Param(s, lstm_w), g.Param(s, lstm_b));
      outs.push_back(st.h);
    }
    Tensor logits = Linear(Concat(outs, 0), g.Param(s, pi_w), g.Param(s, pi_b));
    return -Mean(LogProbOf(logits, actions)) - 0.01f * Mean(CategoricalEntropy(logits));
  }
  int conv_w, conv_b, res_w, res_b, fc_w, fc_b, lstm_w, lstm_b, pi_w, pi_b;
};

TEST(Graph, ArenaStopsGrowingAndLossFalls) {
  ParamStore store;
  TinyNet net(store);
  store.Initialize(3);
  Adam opt(store, {/*learning_rate=*/1e-2f});
  const int t_len = 3, batch = 2;
  Rng rng(5);
  std::vector<float> obs(static_cast<size_t>(t_len * batch * 6 * 6 * 3));
  for (float& v : obs) v = rng.UniformF();
  std::vector<int32_t> actions(t_len * batch);
  for (int32_t& a : actions) a = static_cast<int32_t>(rng.UniformInt(3));

  Graph g;
  std::vector<int64_t> bytes;
  float first = 0.f, last = 0.f;
  for (int step = 0; step < 50; ++step) {
    g.Reset();
    Tensor loss = net.Loss(g, store, g.Constant({t_len * batch, 6, 6, 3}, obs), t_len, batch, actions);
    store.ZeroGrad();
    g.Backward(loss);
    ClipGradNorm(store.grads(), 40.f);
    opt.Step(store);
    bytes.push_back(g.arena().allocated_bytes());
    if (step == 0) first = loss.item();
    last = loss.item();
  }
  for (size_t i = 2; i < bytes.size(); ++i) EXPECT_EQ(bytes[i], bytes[1]) << "step " << i;
  EXPECT_LT(last, first * 0.5f);  // memorises the fixed actions
}

TEST(Graph, NoGradRecordsNothing) {
  ParamStore store;
  TinyNet net(store);
  store.Initialize(3);
  Graph g;
  NoGradGuard guard(g);
  Tensor obs = g.Full({2, 6, 6, 3}, 0.5f);
  Tensor y = Relu(Conv2d3x3(obs, g.Param(store, net.conv_w), g.Param(store, net.conv_b)));
  Tensor p = MaxPool3x3s2(y);
  EXPECT_FALSE(y.requires_grad());
  EXPECT_FALSE(p.requires_grad());
  EXPECT_EQ(y.grad(), nullptr);
  EXPECT_FALSE(g.Param(store, net.conv_w).requires_grad());
  EXPECT_EQ(g.Param(store, net.conv_w).grad(), nullptr);
}

TEST(Graph, SameResultWithAndWithoutGrad) {
  ParamStore store;
  TinyNet net(store);
  store.Initialize(9);
  Rng rng(1);
  std::vector<float> obs(2 * 6 * 6 * 3);
  for (float& v : obs) v = rng.UniformF();
  const int32_t actions[2] = {0, 2};
  Graph g1, g2;
  const float with = net.Loss(g1, store, g1.Constant({2, 6, 6, 3}, obs), 1, 2, actions).item();
  g2.SetGradEnabled(false);
  const float without = net.Loss(g2, store, g2.Constant({2, 6, 6, 3}, obs), 1, 2, actions).item();
  EXPECT_EQ(with, without);
  EXPECT_LT(g2.arena().allocated_bytes(), g1.arena().allocated_bytes());
}

TEST(Graph, ParamGradientsAccumulateAcrossBackwards) {
  ParamStore store;
  const int w = store.Add("w", {2}, Init::Constant(3.f));
  store.Initialize(0);
  store.ZeroGrad();
  Graph g;
  for (int i = 0; i < 2; ++i) {
    g.Reset();
    g.Backward(Sum(Square(g.Param(store, w))));
  }
  EXPECT_FLOAT_EQ(store.grad(w)[0], 12.f);  // 2 * (2 * 3)
  EXPECT_FLOAT_EQ(store.grad(w)[1], 12.f);
}

// Gradient buffers start uninitialised (the first writer assigns): off-path tensors must
// still read zero, an unused branch must not leak into the inputs, x + x must count twice.
TEST(Graph, FirstWriterAssignsAndOffPathIsZero) {
  Graph g;
  for (int round = 0; round < 2; ++round) {  // the 2nd round reuses dirty arena buffers
    const float v[3] = {1.f, -2.f, 3.f};
    Tensor x = g.Variable({3}, v);
    Tensor unused = g.Variable({3}, v);
    Tensor branch = Exp(x);  // computed but not part of the loss
    (void)branch;
    Tensor y = Relu(x) + x;
    Tensor doubled = y + y;
    Tensor off = Tanh(unused);
    g.Backward(Sum(doubled));
    const float expected[3] = {4.f, 2.f, 4.f};
    for (int i = 0; i < 3; ++i) {
      EXPECT_FLOAT_EQ(x.grad()[i], expected[i]);
      EXPECT_EQ(unused.grad()[i], 0.f);
      EXPECT_EQ(off.grad()[i], 0.f);
      EXPECT_EQ(branch.grad()[i], 0.f);
    }
    g.Reset();
  }
}

// An op written outside the library with the plain contract (+= into input.grad).
void TripleBw(Graph& g, Node& n) {
  Node& x = g.node(n.inputs[0]);
  for (int64_t i = 0; i < n.shape.size(); ++i) x.grad[i] += 3.f * n.grad[i];
}
Tensor Triple(Tensor x) {
  Tensor y = x.graph()->NewNode(x.shape(), {x}, &TripleBw);
  for (int64_t i = 0; i < x.size(); ++i) y.data()[i] = 3.f * x.data()[i];
  return y;
}

TEST(Graph, ExternalOpsGetZeroedGradients) {
  Graph g;
  for (int round = 0; round < 3; ++round) {
    g.Reset();
    const float v[2] = {1.f, 2.f};
    Tensor x = g.Variable({2}, v);
    Tensor h = Exp(x);  // h's gradient buffer is written first by the external op
    g.Backward(Sum(Triple(h)));
    EXPECT_FLOAT_EQ(x.grad()[0], 3.f * std::exp(1.f));
    EXPECT_FLOAT_EQ(x.grad()[1], 3.f * std::exp(2.f));
  }
}

TEST(Params, InitialisersAreDeterministicAndShaped) {
  auto make = [](uint64_t seed) {
    ParamStore s;
    s.Add("w", {100, 50});
    s.Add("g", {50, 50}, Init::GlorotUniform());
    s.Add("b", {50}, Init::Zeros());
    s.Add("lstm/b", {8}, Init::LstmBias());
    s.Add("n", {1000}, Init::Normal(0.5f));
    s.Initialize(seed);
    return s;
  };
  ParamStore a = make(1), b = make(1), c = make(2);
  EXPECT_TRUE(std::equal(a.values().begin(), a.values().end(), b.values().begin()));
  EXPECT_FALSE(std::equal(a.values().begin(), a.values().end(), c.values().begin()));
  const float bound = 1.f / std::sqrt(100.f);
  float maxabs = 0.f;
  for (int64_t i = 0; i < 5000; ++i) maxabs = std::max(maxabs, std::abs(a.value(0)[i]));
  EXPECT_LE(maxabs, bound);
  EXPECT_GT(maxabs, 0.9f * bound);
  const float glorot = std::sqrt(6.f / 100.f);
  for (int64_t i = 0; i < 2500; ++i) EXPECT_LE(std::abs(a.value(1)[i]), glorot);
  for (int64_t i = 0; i < 50; ++i) EXPECT_EQ(a.value(2)[i], 0.f);
  const std::vector<float> lstm(a.value(3), a.value(3) + 8);
  EXPECT_EQ(lstm, (std::vector<float>{0, 0, 1, 1, 0, 0, 0, 0}));
  double sq = 0;
  for (int64_t i = 0; i < 1000; ++i) sq += a.value(4)[i] * a.value(4)[i];
  EXPECT_NEAR(std::sqrt(sq / 1000), 0.5, 0.05);
  // Contiguous layout.
  EXPECT_EQ(a.entry(1).offset, 5000);
  EXPECT_EQ(a.num_floats(), 5000 + 2500 + 50 + 8 + 1000);
}

TEST(Params, SnapshotRoundTripIsBitExact) {
  ParamStore a;
  a.Add("w", {3, 4});
  a.Add("b", {4});
  a.Initialize(11);
  ParamStore b;
  b.Add("w", {3, 4});
  b.Add("b", {4});
  b.Initialize(12);
  ASSERT_TRUE(b.LoadSnapshot(a.Snapshot(), a.layout_hash()).ok());
  EXPECT_EQ(0, std::memcmp(a.values().data(), b.values().data(), a.values().size_bytes()));
}

TEST(Params, WrongLayoutRefused) {
  ParamStore a;
  a.Add("w", {3, 4});
  a.Add("b", {4});
  ParamStore b;
  b.Add("w", {3, 4});
  b.Add("b", {5});
  b.Initialize(1);
  const std::vector<float> before = b.Snapshot();
  EXPECT_NE(a.layout_hash(), b.layout_hash());
  Status s = b.LoadSnapshot(a.Snapshot(), a.layout_hash());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("expected hash"), std::string::npos) << s.message();
  EXPECT_EQ(b.Snapshot(), before);
  s = b.LoadSnapshot(std::vector<float>(3), b.layout_hash());
  EXPECT_NE(s.message().find("size"), std::string::npos) << s.message();
  s = b.CheckLayout(a.entries());
  EXPECT_NE(s.message().find("entry 1: expected b [5], got b [4]"), std::string::npos) << s.message();
  // Same shapes, different names: a different layout.
  ParamStore c;
  c.Add("v", {3, 4});
  c.Add("b", {4});
  EXPECT_NE(a.layout_hash(), c.layout_hash());
}

}  // namespace
}  // namespace ssc::nn
