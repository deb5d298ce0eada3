// Every kernel path this CPU can run (kernels.h) against naive double-precision loops, on the
// shapes the solver and setter nets use; a small conv + LSTM net's outputs and gradients
// under each path against the plain path; and SSC_KERNELS choosing the path (ctest runs
// KernelsEnv.* with SSC_KERNELS=plain and =avx2: tests/unit/nn/CMakeLists.txt).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/kernels.h"
#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

using kernels::Isa;

std::vector<float> Random(int64_t n, Rng& rng, double lo = -1, double hi = 1) {
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = static_cast<float>(rng.Uniform(lo, hi));
  return v;
}

// The paths this CPU runs (plain always).
std::vector<const kernels::Table*> Paths() {
  std::vector<const kernels::Table*> out;
  for (int i = 0; i < kernels::kNumIsas; ++i)
    if (const kernels::Table* t = kernels::ForIsa(static_cast<Isa>(i))) out.push_back(t);
  return out;
}

std::string Name(const kernels::Table& t) { return std::string(kernels::IsaName(t.isa)); }

TEST(Kernels, PlainRunsEverywhereAndBestIsAvailable) {
  ASSERT_NE(kernels::ForIsa(Isa::kPlain), nullptr);
  ASSERT_NE(kernels::ForIsa(kernels::Best()), nullptr);
  for (const kernels::Table* t : Paths()) {
    EXPECT_NE(t->gemm, nullptr);
    // The direct conv is the avx2 and avx512 paths' (the plain path goes through im2col).
    EXPECT_EQ(t->direct_conv != nullptr, t->isa != Isa::kPlain) << Name(*t);
    EXPECT_EQ(t->conv_wgrad != nullptr, t->isa != Isa::kPlain) << Name(*t);
  }
}

struct GemmCase {
  int64_t m, n, k;
};

// Solver net (T+1 = 21, B = 16: 336 rows): torso linear, LSTM input projection and step,
// heads; im2col chunks of the conv fallback; the setter's small MLPs; and tiny products that
// Eigen computes coefficient-wise.
const GemmCase kGemmCases[] = {{336, 256, 3456}, {336, 1024, 320}, {16, 1024, 256}, {336, 64, 256}, {336, 45, 64},
                               {336, 1, 128},    {512, 16, 27},    {512, 27, 16},   {256, 128, 3},  {64, 2, 128},
                               {1, 1, 1},        {3, 5, 7},        {17, 33, 9}};

TEST(Kernels, GemmMatchesNaiveLoopsOnEveryPath) {
  Rng rng(11);
  for (const kernels::Table* t : Paths())
    for (const GemmCase& gc : kGemmCases)
      for (int variant = 0; variant < 8; ++variant) {
        const bool ta = variant & 1, tb = variant & 2, acc = variant & 4;
        // The large products in the forms the ops use them (x W; dX += dY W^T; dW += X^T dY),
        // to keep the naive loops short.
        if (gc.m * gc.n * gc.k > 4'000'000 && variant != 0 && variant != 6 && variant != 5) continue;
        // Leading dimensions 3 wider than the rows, so strided views are covered too.
        const int64_t lda = (ta ? gc.m : gc.k) + 3, ldb = (tb ? gc.k : gc.n) + 3, ldc = gc.n + 3;
        const auto a = Random((ta ? gc.k : gc.m) * lda, rng), b = Random((tb ? gc.n : gc.k) * ldb, rng);
        std::vector<float> c = Random(gc.m * ldc, rng);
        const std::vector<float> c0 = c;
        t->gemm(ta, tb, gc.m, gc.n, gc.k, a.data(), lda, b.data(), ldb, acc, c.data(), ldc);
        for (int64_t i = 0; i < gc.m; ++i)
          for (int64_t j = 0; j < gc.n; ++j) {
            double s = acc ? c0[i * ldc + j] : 0.0, scale = 1.0;
            for (int64_t p = 0; p < gc.k; ++p) {
              const double x = a[ta ? p * lda + i : i * lda + p], y = b[tb ? j * ldb + p : p * ldb + j];
              s += x * y;
              scale += std::abs(x * y);
            }
            ASSERT_NEAR(c[i * ldc + j], s, 2e-6 * scale)
                << Name(*t) << " " << gc.m << "x" << gc.n << "x" << gc.k << " variant " << variant << " at " << i
                << "," << j;
          }
        // The padding between rows is never written.
        for (int64_t i = 0; i < gc.m; ++i)
          for (int64_t j = gc.n; j < ldc; ++j) ASSERT_EQ(c[i * ldc + j], c0[i * ldc + j]) << Name(*t);
      }
}

TEST(Kernels, TanhAndLogisticMatchLibmOnEveryPath) {
  Rng rng(12);
  for (const kernels::Table* t : Paths())
    for (int64_t n : {1, 7, 37, 1024 + 5}) {
      const auto x = Random(n, rng, -20, 20);
      std::vector<float> th(x.size()), lg(x.size()), inplace = x;
      t->tanh(x.data(), th.data(), n);
      t->logistic(x.data(), lg.data(), n);
      t->tanh(inplace.data(), inplace.data(), n);  // aliasing is allowed
      for (int64_t i = 0; i < n; ++i) {
        ASSERT_NEAR(th[i], std::tanh(static_cast<double>(x[i])), 2e-6) << Name(*t) << " x=" << x[i];
        ASSERT_NEAR(lg[i], 1.0 / (1.0 + std::exp(-static_cast<double>(x[i]))), 2e-6) << Name(*t) << " x=" << x[i];
        ASSERT_EQ(inplace[i], th[i]) << Name(*t);
      }
    }
}

struct ConvCase {
  int64_t n, h, w, c, cout;
};

// The solver's convs (72x96 and 22x22 observations: RGB -> 16, 16 -> 16, 16 -> 32,
// 32 -> 32 at each section's resolution), the location net's (16x16: RGB -> 8, 8 -> 8,
// 8 -> 16 and that one's input gradient, 16 -> 8), plus widths that leave a partial tile on
// every path, run-time channel counts and 3 and 4 vectors of outputs.
const ConvCase kConvCases[] = {{2, 72, 96, 3, 16}, {1, 36, 48, 16, 16}, {1, 36, 48, 16, 32}, {2, 18, 24, 32, 32},
                               {2, 9, 12, 32, 32}, {3, 22, 22, 3, 16},  {2, 11, 11, 16, 32}, {2, 6, 6, 32, 32},
                               {2, 5, 17, 5, 16},  {1, 4, 13, 16, 48},  {1, 3, 29, 32, 64},  {1, 1, 1, 3, 16},
                               {3, 16, 16, 3, 8},  {3, 8, 8, 8, 8},     {3, 8, 8, 8, 16},    {3, 8, 8, 16, 8},
                               {2, 5, 17, 5, 8},   {1, 3, 29, 32, 8},   {1, 1, 1, 3, 8}};

// x [n,h,w,c] -> [n,h+2,w+2,c] with a zero border.
std::vector<float> Padded(const ConvCase& cc, const std::vector<float>& x) {
  std::vector<float> pad(static_cast<size_t>(cc.n * (cc.h + 2) * (cc.w + 2) * cc.c), 0.f);
  for (int64_t n = 0; n < cc.n; ++n)
    for (int64_t y = 0; y < cc.h; ++y)
      for (int64_t xx = 0; xx < cc.w; ++xx)
        for (int64_t c = 0; c < cc.c; ++c)
          pad[static_cast<size_t>(((n * (cc.h + 2) + y + 1) * (cc.w + 2) + xx + 1) * cc.c + c)] =
              x[static_cast<size_t>(((n * cc.h + y) * cc.w + xx) * cc.c + c)];
  return pad;
}

TEST(Kernels, DirectConvMatchesNaiveLoopsOnEveryPath) {
  Rng rng(13);
  for (const kernels::Table* t : Paths()) {
    if (t->direct_conv == nullptr) continue;
    for (const ConvCase& cc : kConvCases)
      for (int mode = 0; mode < 3; ++mode) {  // bias, accumulate, from zero
        const kernels::ConvGeom gm{cc.n, cc.h, cc.w, cc.c, cc.cout};
        const auto x = Random(cc.n * cc.h * cc.w * cc.c, rng), w = Random(9 * cc.c * cc.cout, rng);
        const auto bias = Random(cc.cout, rng);
        const auto pad = Padded(cc, x);
        std::vector<float> out = Random(cc.n * cc.h * cc.w * cc.cout, rng);
        const std::vector<float> out0 = out;
        t->direct_conv(gm, pad.data(), w.data(), mode == 0 ? bias.data() : nullptr, mode == 1, out.data());
        for (int64_t n = 0; n < cc.n; ++n)
          for (int64_t i = 0; i < cc.h; ++i)
            for (int64_t j = 0; j < cc.w; ++j)
              for (int64_t o = 0; o < cc.cout; ++o) {
                const int64_t at = ((n * cc.h + i) * cc.w + j) * cc.cout + o;
                double s = mode == 0 ? bias[o] : (mode == 1 ? out0[at] : 0.0);
                for (int ky = 0; ky < 3; ++ky)
                  for (int kx = 0; kx < 3; ++kx) {
                    const int64_t yy = i + ky - 1, xx = j + kx - 1;
                    if (yy < 0 || yy >= cc.h || xx < 0 || xx >= cc.w) continue;
                    for (int64_t c = 0; c < cc.c; ++c)
                      s += static_cast<double>(x[((n * cc.h + yy) * cc.w + xx) * cc.c + c]) *
                           w[((ky * 3 + kx) * cc.c + c) * cc.cout + o];
                  }
                ASSERT_NEAR(out[at], s, 1e-4) << Name(*t) << " " << cc.h << "x" << cc.w << "x" << cc.c << "->"
                                              << cc.cout << " mode " << mode << " at " << n << "," << i << "," << j
                                              << "," << o;
              }
      }
  }
}

TEST(Kernels, ConvWeightGradientMatchesNaiveLoopsOnEveryPath) {
  Rng rng(14);
  for (const kernels::Table* t : Paths()) {
    if (t->conv_wgrad == nullptr) continue;
    for (const ConvCase& cc : kConvCases) {
      const kernels::ConvGeom gm{cc.n, cc.h, cc.w, cc.c, cc.cout};
      const auto x = Random(cc.n * cc.h * cc.w * cc.c, rng), dy = Random(cc.n * cc.h * cc.w * cc.cout, rng);
      const auto pad = Padded(cc, x);
      std::vector<float> dw = Random(9 * cc.c * cc.cout, rng);
      const std::vector<float> dw0 = dw;
      // Two calls over halves of the batch accumulate like one over all of it.
      t->conv_wgrad(gm, 0, cc.n / 2, pad.data(), dy.data(), dw.data());
      t->conv_wgrad(gm, cc.n / 2, cc.n, pad.data(), dy.data(), dw.data());
      for (int ky = 0; ky < 3; ++ky)
        for (int kx = 0; kx < 3; ++kx)
          for (int64_t c = 0; c < cc.c; ++c)
            for (int64_t o = 0; o < cc.cout; ++o) {
              const int64_t at = ((ky * 3 + kx) * cc.c + c) * cc.cout + o;
              double s = dw0[at], scale = 1.0;
              for (int64_t n = 0; n < cc.n; ++n)
                for (int64_t i = 0; i < cc.h; ++i)
                  for (int64_t j = 0; j < cc.w; ++j) {
                    const int64_t yy = i + ky - 1, xx = j + kx - 1;
                    if (yy < 0 || yy >= cc.h || xx < 0 || xx >= cc.w) continue;
                    const double p = static_cast<double>(x[((n * cc.h + yy) * cc.w + xx) * cc.c + c]) *
                                     dy[((n * cc.h + i) * cc.w + j) * cc.cout + o];
                    s += p;
                    scale += std::abs(p);
                  }
              ASSERT_NEAR(dw[at], s, 2e-6 * scale) << Name(*t) << " " << cc.h << "x" << cc.w << "x" << cc.c << "->"
                                                   << cc.cout << " at " << ky << "," << kx << "," << c << "," << o;
            }
    }
  }
}

// A small solver-like net through the public ops: conv, max-pool, fused relu-conv residual,
// conv to 32 channels, linear, tanh, sigmoid and an LSTM step; its loss, output and every
// input's gradient.
std::vector<float> NetOutputsAndGradients(Isa isa) {
  kernels::SetActiveForTesting(isa);
  Rng rng(21);
  const int64_t n = 3, h = 12, w = 16;
  Graph g;
  Tensor x = g.Variable({n, h, w, 3}, Random(n * h * w * 3, rng));
  Tensor w1 = g.Variable({27, 16}, Random(27 * 16, rng, -0.3, 0.3)), b1 = g.Variable({16}, Random(16, rng));
  Tensor w2 = g.Variable({144, 16}, Random(144 * 16, rng, -0.1, 0.1)), b2 = g.Variable({16}, Random(16, rng));
  Tensor w3 = g.Variable({144, 32}, Random(144 * 32, rng, -0.1, 0.1)), b3 = g.Variable({32}, Random(32, rng));
  Tensor wl = g.Variable({6 * 8 * 32, 24}, Random(6 * 8 * 32 * 24, rng, -0.05, 0.05));
  Tensor bl = g.Variable({24}, Random(24, rng));
  Tensor wc = g.Variable({24 + 8, 32}, Random(32 * 32, rng, -0.3, 0.3)), bc = g.Variable({32}, Random(32, rng));
  Tensor h0 = g.Variable({n, 8}, Random(n * 8, rng)), c0 = g.Variable({n, 8}, Random(n * 8, rng));
  Tensor y = MaxPool3x3s2(Conv2d3x3(x, w1, b1));
  y = y + ReluConv2d3x3(y, w2, b2);
  y = Relu(Conv2d3x3(y, w3, b3));
  Tensor f = Tanh(Linear(Reshape(y, {n, 6 * 8 * 32}), wl, bl));
  const LstmState s = LstmCell(f, {h0, c0}, wc, bc);
  Tensor out = Sigmoid(s.h) * s.c;
  Tensor loss = Sum(Square(out)) + Mean(f);
  g.Backward(loss);
  std::vector<float> all(out.data(), out.data() + out.size());
  all.push_back(loss.item());
  for (Tensor t : {x, w1, b1, w2, b2, w3, b3, wl, bl, wc, bc, h0, c0})
    all.insert(all.end(), t.grad(), t.grad() + t.size());
  return all;
}

TEST(Kernels, EveryPathGivesThePlainPathsNetOutputsAndGradients) {
  const std::vector<float> plain = NetOutputsAndGradients(Isa::kPlain);
  for (const kernels::Table* t : Paths()) {
    const std::vector<float> got = NetOutputsAndGradients(t->isa);
    ASSERT_EQ(got.size(), plain.size());
    for (size_t i = 0; i < got.size(); ++i)
      ASSERT_NEAR(got[i], plain[i], 1e-4 + 1e-4 * std::abs(plain[i])) << Name(*t) << " value " << i;
  }
  kernels::SetActiveForTesting(kernels::Best());
}

// Run by ctest with and without SSC_KERNELS: the active path is the one asked for, or the
// widest the CPU supports; the log line names it.
TEST(KernelsEnv, ActivePathIsTheOneAskedFor) {
  const char* env = std::getenv("SSC_KERNELS");
  const std::string want = env != nullptr ? env : "";
  Isa expect = kernels::Best();
  if (!want.empty()) {
    bool known = false;
    for (int i = 0; i < kernels::kNumIsas; ++i)
      if (want == kernels::IsaName(static_cast<Isa>(i))) {
        expect = static_cast<Isa>(i);
        known = true;
      }
    ASSERT_TRUE(known) << "SSC_KERNELS=" << want;
    if (kernels::ForIsa(expect) == nullptr) GTEST_SKIP() << "this CPU cannot run the " << want << " kernels";
  }
  EXPECT_EQ(kernels::Active().isa, expect);
  const std::string line = kernels::Describe();
  EXPECT_EQ(line.rfind("nn kernels: " + std::string(kernels::IsaName(expect)) + " (", 0), 0u) << line;
  if (!want.empty()) {
    EXPECT_NE(line.find("SSC_KERNELS=" + want), std::string::npos) << line;
  }
}

TEST(KernelsEnvDeathTest, AnUnknownPathIsRefused) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(
      {
        setenv("SSC_KERNELS", "avx9000", 1);
        (void)kernels::Active();
      },
      "SSC_KERNELS=avx9000 is not a kernel path");
}

}  // namespace
}  // namespace ssc::nn
