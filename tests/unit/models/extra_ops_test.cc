#include "common/models/extra_ops.h"

#include <gtest/gtest.h>

#include "tests/unit/models/grad_check.h"

namespace ssc::models {
namespace {

using testing::ExpectGradientsMatch;
using testing::RandomVector;
using testing::WeightedSum;

constexpr int kSteps = 4, kBatch = 3, kHidden = 5;

struct LstmInputs {
  std::vector<float> gates_x, w_h, h0, c0;
  std::vector<uint8_t> starts;
};

LstmInputs MakeInputs(uint64_t seed) {
  Rng rng(seed);
  LstmInputs in;
  in.gates_x = RandomVector(kSteps * kBatch * 4 * kHidden, rng, -1.5, 1.5);
  in.w_h = RandomVector(kHidden * 4 * kHidden, rng, -0.6, 0.6);
  in.h0 = RandomVector(kBatch * kHidden, rng);
  in.c0 = RandomVector(kBatch * kHidden, rng);
  in.starts.assign(kSteps * kBatch, 0);
  in.starts[1] = 1;                // sequence 1 restarts at t = 0 (ignores h0, c0)
  in.starts[2 * kBatch + 2] = 1;   // sequence 2 restarts at t = 2
  return in;
}

TEST(LstmSequenceTest, MatchesLstmCellSteps) {
  const LstmInputs in = MakeInputs(1);
  nn::Graph g;
  nn::NoGradGuard no_grad(g);
  const nn::Tensor gx = g.Constant({kSteps * kBatch, 4 * kHidden}, in.gates_x);
  const nn::Tensor wh = g.Constant({kHidden, 4 * kHidden}, in.w_h);
  const nn::Tensor h0 = g.Constant({kBatch, kHidden}, in.h0), c0 = g.Constant({kBatch, kHidden}, in.c0);
  const auto seq = LstmSequence(gx, wh, h0, c0, kSteps, in.starts);
  // Reference: nn::LstmCell with x = identity rows so that x W_x = gates_x[t] (W_x = I, b = 0).
  std::vector<float> w_ref((4 * kHidden + kHidden) * 4 * kHidden, 0.f);
  for (int k = 0; k < 4 * kHidden; ++k) w_ref[static_cast<size_t>(k * 4 * kHidden + k)] = 1.f;
  std::copy(in.w_h.begin(), in.w_h.end(), w_ref.begin() + 4 * kHidden * 4 * kHidden);
  const nn::Tensor w = g.Constant({5 * kHidden, 4 * kHidden}, w_ref);
  const nn::Tensor b = g.Full({4 * kHidden}, 0.f);
  nn::LstmState s{h0, c0};
  for (int t = 0; t < kSteps; ++t) {
    std::vector<float> keep(kBatch);
    for (int i = 0; i < kBatch; ++i) keep[static_cast<size_t>(i)] = in.starts[static_cast<size_t>(t * kBatch + i)] ? 0.f : 1.f;
    const nn::Tensor mask = g.Constant({kBatch, 1}, keep);
    s = nn::LstmCell(nn::Slice(gx, 0, t * kBatch, kBatch), {s.h * mask, s.c * mask}, w, b);
    for (int k = 0; k < kBatch * kHidden; ++k)
      EXPECT_NEAR(seq.h.data()[t * kBatch * kHidden + k], s.h.data()[k], 1e-5) << "t " << t << " k " << k;
  }
  for (int k = 0; k < kBatch * kHidden; ++k) {
    EXPECT_NEAR(seq.c_last.data()[k], s.c.data()[k], 1e-5);
    EXPECT_EQ(seq.h_last.data()[k], seq.h.data()[(kSteps - 1) * kBatch * kHidden + k]);
  }
}

TEST(LstmSequenceTest, GradientsMatchFiniteDifferences) {
  LstmInputs in = MakeInputs(2);
  nn::Graph g;
  struct Vars { nn::Tensor gx, wh, h0, c0; };
  auto build = [&](bool grad, Vars* vars) {
    g.Reset();
    g.SetGradEnabled(grad);
    Vars v{g.Variable({kSteps * kBatch, 4 * kHidden}, in.gates_x), g.Variable({kHidden, 4 * kHidden}, in.w_h),
           g.Variable({kBatch, kHidden}, in.h0), g.Variable({kBatch, kHidden}, in.c0)};
    const auto seq = LstmSequence(v.gx, v.wh, v.h0, v.c0, kSteps, in.starts);
    if (vars) *vars = v;
    return WeightedSum(g, seq.h, 1) + WeightedSum(g, seq.c_last, 2);
  };
  auto eval = [&] {
    const double l = build(false, nullptr).item();
    g.SetGradEnabled(true);
    return l;
  };
  Vars v;
  g.Backward(build(true, &v));
  auto grad_of = [](nn::Tensor t) { return std::vector<float>(t.grad(), t.grad() + t.size()); };
  const auto ggx = grad_of(v.gx), gwh = grad_of(v.wh), gh0 = grad_of(v.h0), gc0 = grad_of(v.c0);
  const testing::GradCheckOptions smooth{.eps = 1e-2, .max_coords = 60, .kinks = false};
  ExpectGradientsMatch("lstm gates_x", in.gates_x, ggx, eval, {}, smooth);
  ExpectGradientsMatch("lstm w_h", in.w_h, gwh, eval, {}, smooth);
  ExpectGradientsMatch("lstm h0", in.h0, gh0, eval, {}, smooth);
  ExpectGradientsMatch("lstm c0", in.c0, gc0, eval, {}, smooth);
  // Sequence 1 restarts at t = 0: its initial state gets no gradient.
  for (int j = 0; j < kHidden; ++j) {
    EXPECT_EQ(gh0[static_cast<size_t>(kHidden + j)], 0.f);
    EXPECT_EQ(gc0[static_cast<size_t>(kHidden + j)], 0.f);
  }
}

}  // namespace
}  // namespace ssc::models
