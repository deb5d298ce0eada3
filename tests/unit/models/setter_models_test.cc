#include "common/models/setter_models.h"

#include <gtest/gtest.h>

#include "tests/unit/models/grad_check.h"

namespace ssc::models {
namespace {

using testing::CoordsPerEntry;
using testing::ExpectGradientsMatch;
using testing::RandomVector;
using testing::WeightedSum;

// Checks parameter and input gradients of `forward` (inputs: one Variable of shape
// [n, width]) on the models registered in `store`.
void CheckModel(const std::string& what, nn::ParamStore& store, int n, int width,
                const std::function<nn::Tensor(nn::Graph&, nn::Tensor)>& forward, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> input = RandomVector(static_cast<size_t>(n * width), rng);
  nn::Graph g;
  auto build = [&](bool grad, nn::Tensor* var) {
    g.Reset();
    g.SetGradEnabled(grad);
    const nn::Tensor v = g.Variable({n, width}, input);
    if (var) *var = v;
    return WeightedSum(g, forward(g, v), seed);
  };
  auto eval = [&] {
    const double l = build(false, nullptr).item();
    g.SetGradEnabled(true);
    return l;
  };
  store.ZeroGrad();
  nn::Tensor var;
  g.Backward(build(true, &var));
  const std::vector<float> gp(store.grads().begin(), store.grads().end());
  const std::vector<float> gi(var.grad(), var.grad() + input.size());
  ExpectGradientsMatch(what + " params", store.values(), gp, eval, CoordsPerEntry(store, 3, seed));
  ExpectGradientsMatch(what + " input", input, gi, eval);
}

TEST(JudgeTest, GradientsWithAndWithoutFeatures) {
  {
    nn::ParamStore store;
    Judge judge({/*goal_dim=*/3, /*feature_dim=*/0, /*feature_scale=*/1.f, /*hidden=*/8, /*layers=*/3}, store);
    store.Initialize(1);
    CheckModel("judge", store, 4, 3, [&](nn::Graph& g, nn::Tensor x) { return judge.Logit(g, x); }, 3);
  }
  {
    nn::ParamStore store;
    // A visible feature scale (the paper's 1e-6 would hide the features from a finite difference).
    Judge judge({/*goal_dim=*/2, /*feature_dim=*/3, /*feature_scale=*/0.5f, /*hidden=*/8, /*layers=*/3}, store);
    store.Initialize(2);
    CheckModel("conditioned judge", store, 4, 5,
               [&](nn::Graph& g, nn::Tensor x) {
                 return judge.Logit(g, nn::Slice(x, -1, 0, 2), nn::Slice(x, -1, 2, 3));
               },
               4);
  }
}

// With a logit bound b the judge's logit is b tanh(raw / b): same gradients check, and
// |J| <= b however large the raw logit.
TEST(JudgeTest, BoundedLogitGradientsAndRange) {
  nn::ParamStore store;
  Judge judge({/*goal_dim=*/2, /*feature_dim=*/0, /*feature_scale=*/1.f, /*hidden=*/8, /*layers=*/2,
               /*logit_bound=*/1.5f},
              store);
  store.Initialize(6);
  CheckModel("bounded judge", store, 4, 2, [&](nn::Graph& g, nn::Tensor x) { return judge.Logit(g, x); }, 7);
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const nn::Tensor far = judge.Logit(g, g.Constant({2, 2}, std::vector<float>{1e4f, -1e4f, -1e4f, 1e4f}));
  for (int i = 0; i < 2; ++i) EXPECT_LE(std::abs(far.data()[i]), 1.5f);
}

TEST(JudgeTest, OutputIsOneLogitPerGoalAndFeaturesAreScaled) {
  nn::ParamStore store;
  Judge judge({/*goal_dim=*/2, /*feature_dim=*/2, /*feature_scale=*/0.f, /*hidden=*/8, /*layers=*/3}, store);
  store.Initialize(5);
  nn::Graph g;
  const nn::Tensor goal = g.Constant({2, 2}, std::vector<float>{0.1f, 0.2f, 0.3f, 0.4f});
  const nn::Tensor a = judge.Logit(g, goal, g.Full({2, 2}, 1.f));
  const nn::Tensor b = judge.Logit(g, goal, g.Full({2, 2}, -7.f));
  EXPECT_EQ(a.shape(), (nn::Shape{2, 1}));
  // Scale 0: the features cannot matter.
  EXPECT_EQ(a.data()[0], b.data()[0]);
  EXPECT_EQ(a.data()[1], b.data()[1]);
  Config config;
  auto jc = JudgeConfig::FromConfig(config, 4, 0);
  ASSERT_TRUE(jc.ok());
  EXPECT_EQ(jc->hidden, 64);
  EXPECT_EQ(jc->layers, 3);
}

TEST(CriticTest, GradientsAndClipping) {
  nn::ParamStore store;
  WassersteinCritic critic({/*goal_dim=*/3, /*hidden=*/{8, 8, 8}, /*clip=*/0.1f}, store);
  store.Initialize(6);
  CheckModel("critic", store, 4, 3, [&](nn::Graph& g, nn::Tensor x) { return critic.Score(g, x); }, 5);
  bool any_outside = false;
  for (float v : store.values()) any_outside = any_outside || std::abs(v) > 0.1f;
  ASSERT_TRUE(any_outside) << "the test needs weights outside the clip range";
  critic.ClipParameters();
  for (float v : store.values()) {
    EXPECT_LE(v, 0.1f);
    EXPECT_GE(v, -0.1f);
  }
}

TEST(CriticTest, ClipLeavesOtherModelsOfTheStoreAlone) {
  nn::ParamStore store;
  Judge judge({2, 0, 1.f, 8, 3}, store);
  WassersteinCritic critic({2, {8}, 0.01f}, store);
  store.Initialize(7);
  const std::vector<float> before(store.values().begin(), store.values().end());
  critic.ClipParameters();
  for (int i : judge.ParamIndices())
    for (int64_t k = 0; k < store.entry(i).shape.size(); ++k)
      EXPECT_EQ(store.value(i)[k], before[static_cast<size_t>(store.entry(i).offset + k)]);
}

TEST(GoalGanTest, GeneratorStaysInBoundsAndGradientsMatch) {
  GoalGanConfig c;
  c.goal_dim = 2;
  c.low = {-1.f, 0.f};
  c.high = {1.f, 5.f};
  c.generator_hidden = {8, 8, 8};
  c.discriminator_hidden = {8, 8, 8};
  nn::ParamStore gen_store, disc_store;
  GoalGanGenerator gen(c, gen_store);
  GoalGanDiscriminator disc(c, disc_store);
  gen_store.Initialize(9);  // few of its coordinates sit on a leaky-ReLU kink at this seed
  disc_store.Initialize(9);
  // Huge noise pushes the generator's pre-squash outputs far out: goals stay in the box.
  nn::Graph g;
  const nn::Tensor goals = gen.Generate(g, g.Full({1, 2}, 1e4f));
  EXPECT_GE(goals.data()[0], -1.f);
  EXPECT_LE(goals.data()[0], 1.f);
  EXPECT_GE(goals.data()[1], 0.f);
  EXPECT_LE(goals.data()[1], 5.f);
  CheckModel("gan generator", gen_store, 4, 2, [&](nn::Graph& gr, nn::Tensor x) { return gen.Generate(gr, x); }, 10);
  CheckModel("gan discriminator", disc_store, 4, 2, [&](nn::Graph& gr, nn::Tensor x) { return disc.Score(gr, x); },
             11);
}

TEST(ConditioningNetTest, GradientsWithRespectToImageAndParams) {
  nn::ParamStore store;
  ConditioningNet net({/*height=*/6, /*width=*/5, /*in_channels=*/3, /*channels=*/{2, 2}, /*blocks=*/1, /*torso=*/4},
                      store);
  store.Initialize(12);
  EXPECT_EQ(net.feature_dim(), 4);
  CheckModel("conditioning resnet", store, 2, 6 * 5 * 3,
             [&](nn::Graph& g, nn::Tensor x) { return net.Features(g, nn::Reshape(x, {2, 6, 5, 3})); }, 13);
  // uint8 input path: [0, 255] -> [0, 1].
  nn::Graph g;
  std::vector<uint8_t> obs(2 * 6 * 5 * 3, 255);
  const nn::Tensor a = net.Features(g, 2, obs);
  const nn::Tensor b = net.Features(g, g.Full({2, 6, 5, 3}, 1.f));
  for (int i = 0; i < 8; ++i) EXPECT_EQ(a.data()[i], b.data()[i]);
}

}  // namespace
}  // namespace ssc::models
