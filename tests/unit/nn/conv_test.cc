// Conv and max-pool forward against direct loops (the gradient check covers backward).
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <thread>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/nn.h"
#include "common/nn/parallel.h"

namespace ssc::nn {
namespace {

std::vector<float> Random(int64_t n, Rng& rng) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.Uniform(-1, 1));
  return v;
}

struct Dims {
  int64_t n, h, w, c, co;
};

class ConvShapes : public ::testing::TestWithParam<Dims> {};

TEST_P(ConvShapes, MatchesDirectLoops) {
  const Dims d = GetParam();
  Rng rng(d.h * 100 + d.w);
  const auto x = Random(d.n * d.h * d.w * d.c, rng), w = Random(9 * d.c * d.co, rng), b = Random(d.co, rng);
  Graph g;
  Tensor y = Conv2d3x3(g.Constant({d.n, d.h, d.w, d.c}, x), g.Constant({9 * d.c, d.co}, w),
                       g.Constant({d.co}, b));
  ASSERT_EQ(y.shape(), Shape({d.n, d.h, d.w, d.co}));
  for (int64_t n = 0; n < d.n; ++n)
    for (int64_t i = 0; i < d.h; ++i)
      for (int64_t j = 0; j < d.w; ++j)
        for (int64_t o = 0; o < d.co; ++o) {
          double s = b[o];
          for (int ky = 0; ky < 3; ++ky)
            for (int kx = 0; kx < 3; ++kx) {
              const int64_t yy = i + ky - 1, xx = j + kx - 1;
              if (yy < 0 || yy >= d.h || xx < 0 || xx >= d.w) continue;
              for (int64_t c = 0; c < d.c; ++c)
                s += static_cast<double>(x[((n * d.h + yy) * d.w + xx) * d.c + c]) *
                     w[((ky * 3 + kx) * d.c + c) * d.co + o];
            }
          ASSERT_NEAR(y.data()[((n * d.h + i) * d.w + j) * d.co + o], s, 1e-4)
              << n << "," << i << "," << j << "," << o;
        }
}

INSTANTIATE_TEST_SUITE_P(Nn, ConvShapes,
                         ::testing::Values(Dims{2, 5, 7, 3, 16}, Dims{1, 9, 12, 32, 32}, Dims{3, 11, 11, 16, 32},
                                           Dims{1, 1, 1, 4, 8}, Dims{2, 22, 22, 3, 16}, Dims{1, 6, 8, 5, 7},
                                           // direct kernels with a run-time channel count, 3 and 4 vectors
                                           Dims{2, 5, 9, 8, 16}, Dims{1, 4, 10, 16, 48}, Dims{1, 3, 29, 32, 64},
                                           Dims{1, 2, 31, 3, 32},
                                           // Cout 8 (the location net's first section)
                                           Dims{2, 16, 16, 3, 8}, Dims{2, 8, 8, 8, 8}, Dims{1, 3, 29, 5, 8}));

TEST(MaxPool, MatchesDirectLoops) {
  Rng rng(4);
  for (auto [h, w] : std::vector<std::pair<int64_t, int64_t>>{{5, 6}, {4, 4}, {1, 1}, {22, 22}, {9, 12}}) {
    const int64_t n = 2, c = 5;
    const auto x = Random(n * h * w * c, rng);
    Graph g;
    Tensor y = MaxPool3x3s2(g.Constant({n, h, w, c}, x));
    const int64_t ho = (h - 1) / 2 + 1, wo = (w - 1) / 2 + 1;
    ASSERT_EQ(y.shape(), Shape({n, ho, wo, c}));
    for (int64_t b = 0; b < n; ++b)
      for (int64_t i = 0; i < ho; ++i)
        for (int64_t j = 0; j < wo; ++j)
          for (int64_t k = 0; k < c; ++k) {
            float m = -INFINITY;
            for (int64_t yy = 2 * i - 1; yy <= 2 * i + 1; ++yy)
              for (int64_t xx = 2 * j - 1; xx <= 2 * j + 1; ++xx)
                if (yy >= 0 && yy < h && xx >= 0 && xx < w) m = std::max(m, x[((b * h + yy) * w + xx) * c + k]);
            ASSERT_EQ(y.data()[((b * ho + i) * wo + j) * c + k], m);
          }
  }
}

// Ties: the gradient goes to exactly one element of the window (the first in (ky,kx) order).
TEST(MaxPool, TieGradientGoesToOneElement) {
  Graph g;
  std::vector<float> x(3 * 3, 1.f);
  Tensor t = g.Variable({1, 3, 3, 1}, x);
  g.Backward(Sum(MaxPool3x3s2(t)));
  float total = 0.f;
  for (int i = 0; i < 9; ++i) total += t.grad()[i];
  EXPECT_EQ(total, 4.f);  // 4 output windows, each sends 1
  // Windows start at (0,0), (0,1), (1,0), (1,1): each sends its gradient to its first element.
  const std::vector<float> expected = {1, 1, 0, 1, 1, 0, 0, 0, 0};
  EXPECT_EQ(std::vector<float>(t.grad(), t.grad() + 9), expected);
}

}  // namespace
}  // namespace ssc::nn

namespace ssc::nn {
namespace {

TEST(Conv, FusedReluMatchesComposite) {
  Rng rng(12);
  const auto x = Random(2 * 7 * 9 * 16, rng), w = Random(144 * 16, rng), b = Random(16, rng);
  Graph g;
  Tensor xa = g.Variable({2, 7, 9, 16}, x), xb = g.Variable({2, 7, 9, 16}, x);
  Tensor wt = g.Constant({144, 16}, w), bt = g.Constant({16}, b);
  Tensor fused = ReluConv2d3x3(xa, wt, bt), composite = Conv2d3x3(Relu(xb), wt, bt);
  g.Backward(Sum(Square(fused)) + Sum(Square(composite)));
  for (int64_t i = 0; i < fused.size(); ++i) ASSERT_FLOAT_EQ(fused.data()[i], composite.data()[i]);
  for (int64_t i = 0; i < xa.size(); ++i) ASSERT_NEAR(xa.grad()[i], xb.grad()[i], 1e-5f) << i;
}

// Two threads split the batch: forward and input gradient are identical, the weight
// gradient differs only by summation order.
TEST(Conv, TwoThreadsMatchOne) {
  Rng rng(8);
  const auto x = Random(8 * 36 * 48 * 16, rng), w = Random(144 * 16, rng), b = Random(16, rng);
  auto run = [&](int threads, std::vector<float>* y, std::vector<float>* dx, std::vector<float>* dw) {
    SetNumThreads(threads);
    Graph g;
    Tensor xt = g.Variable({8, 36, 48, 16}, x), wt = g.Variable({144, 16}, w);
    Tensor out = Conv2d3x3(xt, wt, g.Constant({16}, b));
    g.Backward(Sum(Square(out)));
    y->assign(out.data(), out.data() + out.size());
    dx->assign(xt.grad(), xt.grad() + xt.size());
    dw->assign(wt.grad(), wt.grad() + wt.size());
    SetNumThreads(1);
  };
  std::vector<float> y1, dx1, dw1, y2, dx2, dw2;
  run(1, &y1, &dx1, &dw1);
  run(2, &y2, &dx2, &dw2);
  EXPECT_EQ(y1, y2);
  EXPECT_EQ(dx1, dx2);
  for (size_t i = 0; i < dw1.size(); ++i) ASSERT_NEAR(dw1[i], dw2[i], 1e-3f * (1.f + std::abs(dw1[i]))) << i;
}

// The persistent pool behind ParallelFor: every part of every call runs exactly once, also
// with calls coming from two threads at once and late-waking workers.
TEST(Parallel, EveryPartRunsOnceAcrossManyCalls) {
  SetNumThreads(4);
  auto hammer = [](int calls, int64_t* total) {
    for (int c = 0; c < calls; ++c) {
      std::array<std::atomic<int>, 4> hits{};
      internal::ParallelFor(4, /*split=*/true, [&](int part, int64_t b, int64_t e) {
        ASSERT_EQ(e - b, 1);
        hits[static_cast<size_t>(part)].fetch_add(1);
      });
      for (const auto& h : hits) ASSERT_EQ(h.load(), 1);
      *total += 4;
    }
  };
  int64_t a = 0, b = 0;
  std::thread other(hammer, 2000, &b);
  hammer(2000, &a);
  other.join();
  SetNumThreads(1);
  EXPECT_EQ(a + b, 16000);
}

}  // namespace
}  // namespace ssc::nn
