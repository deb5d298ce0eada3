// Gradient check of every op: analytic gradients from Backward() against central
// differences of the float forward (accumulated in double), with per-op step and tolerance.
// Kinks (relu, abs, clip, min/max, max-pool ties) are avoided by choosing inputs away from
// them: the perturbation never crosses a kink.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

enum class Domain {
  kAny,        // U(-1, 1)
  kPositive,   // U(0.5, 1.5)
  kAwayFromZero,  // +-U(0.2, 1)
  kDistinct,   // a shuffled grid of values 0.05 apart (max-pool: no near ties)
  kProbability,  // U(0.05, 0.95)
};

struct GradCase {
  GradCase(std::string n, std::vector<Shape> s, std::vector<Domain> d, std::function<Tensor(std::vector<Tensor>&)> f,
           float e = 1e-2f, float t = 1e-2f)
      : name(std::move(n)), shapes(std::move(s)), domains(std::move(d)), fn(std::move(f)), eps(e), tol(t) {}
  std::string name;
  std::vector<Shape> shapes;
  std::vector<Domain> domains;  // one per input (missing: kAny)
  std::function<Tensor(std::vector<Tensor>&)> fn;
  float eps = 1e-2f;
  float tol = 1e-2f;
  std::vector<bool> check;  // per input; missing: true
};

std::vector<float> MakeValues(const Shape& s, Domain d, Rng& rng) {
  std::vector<float> v(static_cast<size_t>(s.size()));
  switch (d) {
    case Domain::kAny:
      for (float& x : v) x = static_cast<float>(rng.Uniform(-1, 1));
      break;
    case Domain::kPositive:
      for (float& x : v) x = static_cast<float>(rng.Uniform(0.5, 1.5));
      break;
    case Domain::kAwayFromZero:
      for (float& x : v) x = static_cast<float>((rng.Uniform() < 0.5 ? -1 : 1) * rng.Uniform(0.2, 1.0));
      break;
    case Domain::kDistinct: {
      for (size_t i = 0; i < v.size(); ++i) v[i] = -1.f + 0.05f * static_cast<float>(i);
      for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.UniformInt(i)]);
      break;
    }
    case Domain::kProbability:
      for (float& x : v) x = static_cast<float>(rng.Uniform(0.05, 0.95));
      break;
  }
  return v;
}

// Projects the output on fixed random weights: L = sum(y * r).
double Project(Tensor y, const std::vector<float>& r) {
  double s = 0.0;
  for (int64_t i = 0; i < y.size(); ++i) s += static_cast<double>(y.data()[i]) * r[static_cast<size_t>(i)];
  return s;
}

void RunGradCheck(const GradCase& c, uint64_t seed = 7) {
  SCOPED_TRACE(c.name);
  Rng rng(seed);
  std::vector<std::vector<float>> inputs;
  for (size_t k = 0; k < c.shapes.size(); ++k)
    inputs.push_back(MakeValues(c.shapes[k], k < c.domains.size() ? c.domains[k] : Domain::kAny, rng));

  auto forward = [&](Graph& g, bool variables) {
    std::vector<Tensor> ts;
    for (size_t k = 0; k < c.shapes.size(); ++k)
      ts.push_back(variables ? g.Variable(c.shapes[k], inputs[k]) : g.Constant(c.shapes[k], inputs[k]));
    Tensor y = c.fn(ts);
    return std::make_pair(ts, y);
  };

  Graph g;
  auto [ts, y] = forward(g, true);
  std::vector<float> r(static_cast<size_t>(y.size()));
  for (float& x : r) x = static_cast<float>(rng.Uniform(-1, 1));
  Tensor loss = Sum(Mul(y, g.Constant(y.shape(), r)));
  g.Backward(loss);

  Graph ng;
  for (size_t k = 0; k < inputs.size(); ++k) {
    if (k < c.check.size() && !c.check[k]) continue;
    ASSERT_NE(ts[k].grad(), nullptr) << "input " << k << " got no gradient";
    std::vector<float> analytic(ts[k].grad(), ts[k].grad() + ts[k].size());
    for (size_t i = 0; i < inputs[k].size(); ++i) {
      const float saved = inputs[k][i];
      inputs[k][i] = saved + c.eps;
      ng.Reset();
      const double lp = Project(forward(ng, false).second, r);
      inputs[k][i] = saved - c.eps;
      ng.Reset();
      const double lm = Project(forward(ng, false).second, r);
      inputs[k][i] = saved;
      const double numeric = (lp - lm) / (2.0 * c.eps);
      const double a = analytic[i];
      EXPECT_NEAR(a, numeric, c.tol * (1.0 + std::abs(numeric))) << "input " << k << " element " << i;
    }
  }
}

Shape S(std::initializer_list<int64_t> d) { return Shape(d); }

std::vector<GradCase> Cases() {
  using T = std::vector<Tensor>&;
  const auto A = Domain::kAny, P = Domain::kPositive, Z = Domain::kAwayFromZero, D = Domain::kDistinct;
  std::vector<GradCase> cs;
  cs.push_back({"matmul", {S({3, 4}), S({4, 5})}, {}, [](T t) { return MatMul(t[0], t[1]); }});
  cs.push_back({"linear", {S({2, 3, 4}), S({4, 5}), S({5})}, {}, [](T t) { return Linear(t[0], t[1], t[2]); }});
  cs.push_back({"linear_nobias", {S({3, 4}), S({4, 2})}, {}, [](T t) { return Linear(t[0], t[1]); }});
  // Broadcasting: same shape, row [D], row [1,D], column [N,1], scalar [1], and on the left.
  for (auto [bname, bshape] : std::vector<std::pair<std::string, Shape>>{
           {"same", S({3, 4})}, {"row", S({4})}, {"row2", S({1, 4})}, {"col", S({3, 1})}, {"scalar", S({1})}}) {
    cs.push_back({"add_" + bname, {S({3, 4}), bshape}, {}, [](T t) { return Add(t[0], t[1]); }});
    cs.push_back({"sub_" + bname, {S({3, 4}), bshape}, {}, [](T t) { return Sub(t[0], t[1]); }});
    cs.push_back({"mul_" + bname, {S({3, 4}), bshape}, {}, [](T t) { return Mul(t[0], t[1]); }});
    cs.push_back({"div_" + bname, {S({3, 4}), bshape}, {A, P}, [](T t) { return Div(t[0], t[1]); }});
    cs.push_back({"mul_left_" + bname, {bshape, S({3, 4})}, {}, [](T t) { return Mul(t[0], t[1]); }});
    cs.push_back({"div_left_" + bname, {bshape, S({3, 4})}, {A, P}, [](T t) { return Div(t[0], t[1]); }});
  }
  cs.push_back({"mul_rank4_col", {S({2, 2, 2, 3}), S({2, 2, 2, 1})}, {}, [](T t) { return Mul(t[0], t[1]); }});
  // min/max: |3a| >= 0.6 and |0.1 b| <= 0.1, so no perturbation flips a comparison.
  cs.push_back({"minimum", {S({3, 4}), S({3, 4})}, {Z, A},
                [](T t) { return Minimum(Scale(t[0], 3.f), Scale(t[1], 0.1f)); }});
  cs.push_back({"maximum", {S({3, 4}), S({3, 4})}, {Z, A},
                [](T t) { return Maximum(Scale(t[0], 3.f), Scale(t[1], 0.1f)); }});
  cs.push_back({"minimum_row", {S({3, 4}), S({4})}, {Z, A},
                [](T t) { return Minimum(Scale(t[0], 3.f), Scale(t[1], 0.1f)); }});
  cs.push_back({"scale", {S({3, 4})}, {}, [](T t) { return Scale(t[0], -2.5f); }});
  cs.push_back({"add_scalar", {S({3, 4})}, {}, [](T t) { return AddScalar(t[0], 0.7f); }});
  cs.push_back({"neg", {S({3, 4})}, {}, [](T t) { return Neg(t[0]); }});
  cs.push_back({"operators", {S({3, 4}), S({4})}, {A, P},
                [](T t) { return (2.f * t[0] + 1.f) / t[1] - (t[0] * t[0] - 0.5f); }});
  cs.push_back({"reciprocal", {S({3, 4})}, {P}, [](T t) { return Reciprocal(t[0]); }});
  // Values -1, -0.95, ..., 0.95: bounds 0.02 away from every value, some inside, some out.
  cs.push_back({"clip", {S({4, 10})}, {D}, [](T t) { return Clip(t[0], -0.33f, 0.27f); }, 1e-3f});
  cs.push_back({"reshape", {S({2, 6})}, {}, [](T t) { return Square(Reshape(t[0], S({3, 4}))); }});
  cs.push_back({"concat0", {S({2, 3}), S({1, 3}), S({3, 3})}, {},
                [](T t) { return Square(Concat({t[0], t[1], t[2]}, 0)); }});
  cs.push_back({"concat_last", {S({2, 3}), S({2, 1}), S({2, 4})}, {},
                [](T t) { return Square(Concat({t[0], t[1], t[2]}, -1)); }});
  cs.push_back({"slice0", {S({4, 3})}, {}, [](T t) { return Square(Slice(t[0], 0, 1, 2)); }});
  cs.push_back({"slice_last", {S({2, 5})}, {}, [](T t) { return Square(Slice(t[0], -1, 1, 3)); }});
  cs.push_back({"sum", {S({3, 4})}, {}, [](T t) { return Square(Sum(t[0])); }});
  cs.push_back({"mean", {S({3, 4})}, {}, [](T t) { return Square(Mean(t[0])); }});
  cs.push_back({"sum_last", {S({3, 4})}, {}, [](T t) { return Square(SumLast(t[0])); }});
  cs.push_back({"mean_last", {S({2, 3, 4})}, {}, [](T t) { return Square(MeanLast(t[0])); }});
  cs.push_back({"exp", {S({3, 4})}, {}, [](T t) { return Exp(t[0]); }});
  cs.push_back({"log", {S({3, 4})}, {P}, [](T t) { return Log(t[0]); }});
  cs.push_back({"sqrt", {S({3, 4})}, {P}, [](T t) { return Sqrt(t[0]); }});
  cs.push_back({"square", {S({3, 4})}, {}, [](T t) { return Square(t[0]); }});
  cs.push_back({"abs", {S({3, 4})}, {Z}, [](T t) { return Abs(t[0]); }});
  cs.push_back({"relu", {S({3, 4})}, {Z}, [](T t) { return Relu(t[0]); }});
  cs.push_back({"leaky_relu", {S({3, 4})}, {Z}, [](T t) { return LeakyRelu(t[0], 0.1f); }});
  cs.push_back({"tanh", {S({3, 4})}, {}, [](T t) { return Tanh(Scale(t[0], 2.f)); }});
  cs.push_back({"sigmoid", {S({3, 4})}, {}, [](T t) { return Sigmoid(Scale(t[0], 3.f)); }});
  cs.push_back({"atan", {S({3, 4})}, {}, [](T t) { return Atan(Scale(t[0], 2.f)); }});
  cs.push_back({"softplus", {S({3, 4})}, {}, [](T t) { return Softplus(Scale(t[0], 4.f)); }});
  cs.push_back({"log_sigmoid", {S({3, 4})}, {}, [](T t) { return LogSigmoid(Scale(t[0], 4.f)); }});
  cs.push_back({"log_softmax", {S({3, 5})}, {}, [](T t) { return LogSoftmax(Scale(t[0], 3.f)); }});
  cs.push_back({"softmax", {S({3, 5})}, {}, [](T t) { return Softmax(Scale(t[0], 3.f)); }});
  cs.push_back({"entropy", {S({4, 5})}, {}, [](T t) { return CategoricalEntropy(Scale(t[0], 3.f)); }});
  cs.push_back({"log_prob_of", {S({4, 5})}, {}, [](T t) {
                  const int32_t a[4] = {0, 4, 2, 2};
                  return LogProbOf(Scale(t[0], 3.f), a);
                }});
  cs.push_back({"gather", {S({3, 4})}, {}, [](T t) {
                  const int32_t a[3] = {3, 0, 1};
                  return Square(Gather(t[0], a));
                }});
  cs.push_back({"squared_error", {S({3, 4}), S({3, 4})}, {}, [](T t) { return SquaredError(t[0], t[1]); }});
  cs.push_back({"sigmoid_xent", {S({3, 4}), S({3, 4})}, {A, Domain::kProbability},
                [](T t) { return SigmoidCrossEntropyWithLogits(Scale(t[0], 4.f), t[1]); }});
  cs.push_back({"conv2d", {S({2, 4, 5, 3}), S({27, 4}), S({4})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 1e-2f});
  cs.push_back({"conv2d_1x1_image", {S({1, 1, 1, 2}), S({18, 3}), S({3})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }});
  cs.push_back({"conv2d_wide", {S({1, 3, 3, 16}), S({144, 16}), S({16})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  // The direct (AVX-512) path: Cout 16/32, rows not a multiple of the tile, RGB input.
  cs.push_back({"conv2d_direct_rgb", {S({1, 3, 5, 3}), S({27, 16}), S({16})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"conv2d_direct_32", {S({2, 2, 15, 16}), S({144, 32}), S({32})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"conv2d_direct_runtime_c", {S({1, 3, 5, 8}), S({72, 16}), S({16})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"conv2d_direct_32to16", {S({1, 3, 2, 32}), S({288, 16}), S({16})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  // Cout 8: RGB in, and 8 -> 16 (its input gradient is an 8-channel direct conv).
  cs.push_back({"conv2d_direct_8_rgb", {S({1, 3, 5, 3}), S({27, 8}), S({8})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"conv2d_direct_8to16", {S({1, 3, 5, 8}), S({72, 16}), S({16})}, {},
                [](T t) { return Conv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  // Fused ReLU input: direct (16 and 8 channels) and the composite fallback (3 channels); inputs
  // away from the kink.
  cs.push_back({"relu_conv2d", {S({1, 3, 13, 16}), S({144, 32}), S({32})}, {Z},
                [](T t) { return ReluConv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"relu_conv2d_8", {S({1, 3, 13, 8}), S({72, 8}), S({8})}, {Z},
                [](T t) { return ReluConv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  cs.push_back({"relu_conv2d_fallback", {S({1, 3, 4, 3}), S({27, 4}), S({4})}, {Z},
                [](T t) { return ReluConv2d3x3(t[0], t[1], t[2]); }, 1e-2f, 2e-2f});
  // Distinct values 0.05 apart, step 1e-3: the arg-max never changes.
  cs.push_back({"maxpool", {S({2, 5, 6, 3})}, {D}, [](T t) { return MaxPool3x3s2(t[0]); }, 1e-3f});
  cs.push_back({"maxpool_even", {S({1, 4, 4, 2})}, {D}, [](T t) { return MaxPool3x3s2(t[0]); }, 1e-3f});
  cs.push_back({"lstm_cell", {S({3, 4}), S({3, 5}), S({3, 5}), S({9, 20}), S({20})}, {}, [](T t) {
                  LstmState s = LstmCell(t[0], {t[1], t[2]}, t[3], t[4]);
                  return Concat({s.h, s.c}, -1);
                }});
  cs.push_back({"lstm_reset_mask", {S({2, 3}), S({2, 4}), S({2, 4}), S({7, 16}), S({16})}, {}, [](T t) {
                  Graph& g = *t[0].graph();
                  const float reset[2] = {0.f, 1.f};
                  Tensor keep = 1.f - g.Constant(S({2, 1}), reset);
                  LstmState s = LstmCell(t[0], {Mul(t[1], keep), Mul(t[2], keep)}, t[3], t[4]);
                  return Concat({s.h, s.c}, 0);
                }});
  // A tensor used several times: gradients must accumulate.
  cs.push_back({"reuse", {S({3, 4}), S({4, 4})}, {}, [](T t) {
                  Tensor h = Tanh(MatMul(t[0], t[1]));
                  return Add(Mul(h, h), MatMul(h, t[1])) + t[0];
                }});
  return cs;
}

TEST(GradCheck, EveryOp) {
  for (const GradCase& c : Cases()) RunGradCheck(c);
}

TEST(GradCheck, StopGradientBlocks) {
  Graph g;
  const float v[3] = {1.f, 2.f, 3.f};
  Tensor x = g.Variable(S({3}), v);
  Tensor loss = Sum(Mul(StopGradient(x), x));  // d/dx = stop(x) = x, not 2x
  g.Backward(loss);
  for (int i = 0; i < 3; ++i) EXPECT_FLOAT_EQ(x.grad()[i], v[i]);
}

TEST(GradCheck, NumericallyStableAtExtremes) {
  Graph g;
  const float v[4] = {-200.f, -30.f, 30.f, 200.f};
  Tensor x = g.Variable(S({1, 4}), v);
  Tensor sp = Softplus(x), ls = LogSigmoid(x), lsm = LogSoftmax(x);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(std::isfinite(sp.data()[i]));
    EXPECT_TRUE(std::isfinite(ls.data()[i]));
    EXPECT_TRUE(std::isfinite(lsm.data()[i]));
  }
  EXPECT_FLOAT_EQ(sp.data()[3], 200.f);
  EXPECT_FLOAT_EQ(ls.data()[0], -200.f);
  EXPECT_NEAR(lsm.data()[3], 0.f, 1e-6);
  g.Backward(Sum(sp) + Sum(ls) + Sum(lsm));
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(std::isfinite(x.grad()[i]));
}

}  // namespace
}  // namespace ssc::nn
