// The hot kernels, compiled once per instruction set and chosen at run time, so one binary
// runs on every x86-64 host (a -march=native build died with SIGILL on a CPU without the
// build machine's AVX-512) and still uses the widest vectors the host has.
//
// - avx512: AVX-512F/DQ/BW/VL; the direct 3x3 conv keeps a tile of up to 14 pixels x Cout
//   channels in the 32 zmm registers (8-channel convs: 16 pixels x 8 channels in ymm).
// - avx2:   AVX2 + FMA; the direct conv in tiles of 6 pixels x 16 channels (16 ymm registers;
//   8-channel convs: 12 pixels x 8 channels).
// - plain:  baseline x86-64 (SSE2); convolutions go through im2col + GEMM.
//
// Which one: the widest the CPU supports (cpuid), unless the environment variable
// SSC_KERNELS=avx512|avx2|plain asks for another (to test or benchmark a slower path on a
// fast machine). Chosen once, at the first use; SetNumThreads logs it (every process calls
// that at start-up).
//
// Each path is kernels_isa.cc compiled with its own -m flags and partially linked into one
// object whose symbols are all made local except its entry (common/nn/CMakeLists.txt): the
// Eigen and standard-library templates it instantiates have the same mangled names in every
// path, and without that the linker would keep one copy arbitrarily for the whole program.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace ssc::nn::kernels {

enum class Isa { kPlain = 0, kAvx2 = 1, kAvx512 = 2 };
inline constexpr int kNumIsas = 3;

std::string_view IsaName(Isa isa);  // "plain", "avx2", "avx512"

// A 3x3 stride-1 pad-1 NHWC convolution: x [n, h, w, c] -> [n, h, w, cout].
struct ConvGeom {
  int64_t n, h, w, c, cout;
  int64_t pixels() const { return n * h * w; }
  int64_t k() const { return 9 * c; }
};

struct Table {
  Isa isa;
  // C[m, n] = op(A)[m, k] op(B)[k, n], or += when `accumulate`. Row-major with leading
  // dimensions: A is stored [m, k] (lda >= k), or [k, m] when trans_a (lda >= m); likewise B.
  void (*gemm)(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda,
               const float* b, int64_t ldb, bool accumulate, float* c, int64_t ldc);
  // y[i] = tanh(x[i]), y[i] = 1 / (1 + e^-x[i]) (vectorised; x and y may alias).
  void (*tanh)(const float* x, float* y, int64_t n);
  void (*logistic)(const float* x, float* y, int64_t n);
  // The direct conv (nullptr on the plain path: im2col + gemm instead), for cout in
  // {8, 16, 32, 48, 64}. `pad` is the input with a zero border, [n, h+2, w+2, c]; w is
  // [9c, cout]. out = bias + conv; without a bias out = conv, or out += conv when
  // `accumulate`. Splits over the batch when NumThreads() > 1 and the conv is large.
  void (*direct_conv)(const ConvGeom& gm, const float* pad, const float* w, const float* bias, bool accumulate,
                      float* out);
  // dw [9c, cout] += sum over the images [n0, n1) of the padded input's 3x3 neighbourhood x dy
  // (nullptr on the plain path).
  void (*conv_wgrad)(const ConvGeom& gm, int64_t n0, int64_t n1, const float* pad, const float* dy, float* dw);
};

// The path in use (chosen once: see above). Aborts with a message if SSC_KERNELS names an
// unknown path or one this CPU cannot run.
const Table& Active();
// The table of `isa`, or nullptr if this CPU lacks its instructions (tests run every path the
// host can run against a reference).
const Table* ForIsa(Isa isa);
// The widest path this CPU supports.
Isa Best();
// Tests only: makes `isa` (which this CPU must support) the active path until the next call;
// Active() then returns its table. The ops read the path per call, so a graph must be built
// and differentiated under one path.
void SetActiveForTesting(Isa isa);
// One line for the log: "nn kernels: avx2 (SSC_KERNELS=avx2; the CPU supports avx512)".
std::string Describe();

// Each path's entry (kernels_isa.cc); the only global symbol of its object.
extern "C" const Table* SscNnKernelsPlain();
extern "C" const Table* SscNnKernelsAvx2();
extern "C" const Table* SscNnKernelsAvx512();

}  // namespace ssc::nn::kernels
