// One instruction set's kernels (kernels.h): compiled once per path with
// SSC_NN_KERNEL_ISA = 0 (plain), 1 (avx2) or 2 (avx512) and that path's -m flags, then
// partially linked with every symbol but its entry made local (common/nn/CMakeLists.txt).
//
// The direct 3x3 conv (avx2, avx512): the input comes zero-padded, [N, H+2, W+2, C]; a
// register tile of P output pixels x (a pass of) the output channels accumulates over the 9
// taps and C input channels (the input value broadcast, times a weight row), no im2col. The
// caller runs the input gradient through the same kernel (padded output gradient, flipped
// transposed weights). The weight gradient accumulates, per kernel row ky, G consecutive
// (kx, c) rows of dW (contiguous in dW and in the padded input) over a block of image rows.
#include "common/nn/eigen.h"  // first: see its comment

#include <algorithm>
#include <utility>

#include "common/base/check.h"
#include "common/nn/kernels.h"
#include "common/nn/parallel.h"

#if SSC_NN_KERNEL_ISA == 2
#if !defined(__AVX512F__) || !defined(__AVX512DQ__) || !defined(__AVX512BW__) || !defined(__AVX512VL__)
#error "the avx512 kernels need -mavx512f -mavx512dq -mavx512bw -mavx512vl"
#endif
#define SSC_NN_KERNEL_NS avx512
#define SSC_NN_KERNEL_ENTRY SscNnKernelsAvx512
#define SSC_NN_DIRECT_CONV 1
#elif SSC_NN_KERNEL_ISA == 1
#if !defined(__AVX2__) || !defined(__FMA__) || defined(__AVX512F__)
#error "the avx2 kernels need -mavx2 -mfma and no AVX-512"
#endif
#define SSC_NN_KERNEL_NS avx2
#define SSC_NN_KERNEL_ENTRY SscNnKernelsAvx2
#define SSC_NN_DIRECT_CONV 1
#elif SSC_NN_KERNEL_ISA == 0
#if defined(__AVX__)
#error "the plain kernels are baseline x86-64: no -mavx"
#endif
#define SSC_NN_KERNEL_NS plain
#define SSC_NN_KERNEL_ENTRY SscNnKernelsPlain
#define SSC_NN_DIRECT_CONV 0
#else
#error "SSC_NN_KERNEL_ISA must be 0 (plain), 1 (avx2) or 2 (avx512)"
#endif

#if SSC_NN_DIRECT_CONV
#include <immintrin.h>
#endif

namespace ssc::nn::kernels::SSC_NN_KERNEL_NS {
namespace {

using MatrixRM = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;
using ConstMap = Eigen::Map<const MatrixRM, 0, Stride>;
using Map = Eigen::Map<MatrixRM, 0, Stride>;

template <typename A, typename B>
void Product(const A& a, const B& b, bool accumulate, Map& c) {
  if (accumulate) {
    c.noalias() += a * b;
  } else {
    c.noalias() = a * b;
  }
}

void Gemm(bool trans_a, bool trans_b, int64_t m, int64_t n, int64_t k, const float* a, int64_t lda, const float* b,
          int64_t ldb, bool accumulate, float* c, int64_t ldc) {
  const ConstMap am(a, trans_a ? k : m, trans_a ? m : k, Stride(lda));
  const ConstMap bm(b, trans_b ? n : k, trans_b ? k : n, Stride(ldb));
  Map cm(c, m, n, Stride(ldc));
  if (!trans_a && !trans_b) {
    Product(am, bm, accumulate, cm);
  } else if (!trans_a) {
    Product(am, bm.transpose(), accumulate, cm);
  } else if (!trans_b) {
    Product(am.transpose(), bm, accumulate, cm);
  } else {
    Product(am.transpose(), bm.transpose(), accumulate, cm);
  }
}

void Tanh(const float* x, float* y, int64_t n) {
  Eigen::Map<Eigen::ArrayXf>(y, n) = Eigen::Map<const Eigen::ArrayXf>(x, n).tanh();
}
void Logistic(const float* x, float* y, int64_t n) {
  Eigen::Map<Eigen::ArrayXf>(y, n) = Eigen::Map<const Eigen::ArrayXf>(x, n).logistic();
}

#if SSC_NN_DIRECT_CONV

// Below this many multiply-adds a conv runs on one thread (thread start-up would dominate).
constexpr double kMinParallelMacs = 2e7;

// 8 lanes: the 8-channel convs on both paths (on avx512, AVX-512VL gives them 32 ymm).
struct Ymm {
  using T = __m256;
  static constexpr int kLanes = 8;
  static T Load(const float* p) { return _mm256_loadu_ps(p); }
  static void Store(float* p, T v) { _mm256_storeu_ps(p, v); }
  static T Set1(float x) { return _mm256_set1_ps(x); }
  static T Zero() { return _mm256_setzero_ps(); }
  static T Fma(T a, T b, T c) { return _mm256_fmadd_ps(a, b, c); }
  static T Add(T a, T b) { return _mm256_add_ps(a, b); }
};

// How a Cout = kCo conv is tiled: vector type VT, kNv vectors of channels per pass, kP
// output pixels per register tile, kG dW rows per weight-gradient tile.
template <int kCo>
struct Plan;

#if SSC_NN_KERNEL_ISA == 2
struct Zmm {
  using T = __m512;
  static constexpr int kLanes = 16;
  static T Load(const float* p) { return _mm512_loadu_ps(p); }
  static void Store(float* p, T v) { _mm512_storeu_ps(p, v); }
  static T Set1(float x) { return _mm512_set1_ps(x); }
  static T Zero() { return _mm512_setzero_ps(); }
  static T Fma(T a, T b, T c) { return _mm512_fmadd_ps(a, b, c); }
  static T Add(T a, T b) { return _mm512_add_ps(a, b); }
};
// Cout = 16V channels in one pass (V zmm per pixel); pixels per tile: as many accumulators
// as the 32 registers allow beside V weight vectors and the broadcast.
template <int kCo>
struct Plan {
  static_assert(kCo % 16 == 0 && kCo >= 16 && kCo <= 64);
  static constexpr int V = kCo / 16;
  using VT = Zmm;
  static constexpr int kNv = V;
  static constexpr int kP = V == 1 ? 14 : (V == 2 ? 12 : (V == 3 ? 8 : 6));
  static constexpr int kG = 24 / V;
};
// Cout = 8: one ymm per pixel; 16 pixels (the solver's 16- and 8-pixel rows in one tile)
// and 24 dW rows (3C at C = 8) leave registers spare.
template <>
struct Plan<8> {
  using VT = Ymm;
  static constexpr int kNv = 1, kP = 16, kG = 24;
};
#else
// 16 channels (2 ymm) per pass over Cout: 6 pixels x 2 accumulators + 2 weight vectors + the
// broadcast fill 15 of the 16 registers (the 6x16 shape of BLIS's Haswell SGEMM kernel).
template <int kCo>
struct Plan {
  static_assert(kCo % 16 == 0 && kCo >= 16 && kCo <= 64);
  using VT = Ymm;
  static constexpr int kNv = 2, kP = 6, kG = 6;
};
// Cout = 8: one ymm per pixel; 12 accumulators + the weight + the broadcast (12 divides
// neither 16 nor 8, so those rows take tiles of 8).
template <>
struct Plan<8> {
  using VT = Ymm;
  static constexpr int kNv = 1, kP = 12, kG = 12;
};
#endif

// P output pixels x kNv vectors of channels of a Cout = kCo image. `in` is the tile's
// top-left input pixel in the padded image, `row_stride` the padded row length in floats;
// w, bias and out point at the pass's first channel. The tile starts from the bias if there
// is one, else from `out` (accumulate) or from zero. kC > 0 fixes the input channel count
// at compile time, so that every pixel's input is a constant offset from one pointer
// (otherwise P pointers compete for the registers).
template <typename Vec, int kCo, int kNv, int P, int kC>
inline void Tile(const float* in, int64_t row_stride, int64_t c_runtime, const float* w, const float* bias,
                 bool accumulate, float* out) {
  constexpr int kL = Vec::kLanes;
  const int64_t c = kC > 0 ? kC : c_runtime;
  typename Vec::T acc[P][kNv];
  if (bias != nullptr) {
#pragma GCC unroll 4
    for (int v = 0; v < kNv; ++v) {
      const typename Vec::T b = Vec::Load(bias + kL * v);
#pragma GCC unroll 16
      for (int p = 0; p < P; ++p) acc[p][v] = b;
    }
  } else if (accumulate) {
#pragma GCC unroll 16
    for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
      for (int v = 0; v < kNv; ++v) acc[p][v] = Vec::Load(out + p * kCo + kL * v);
  } else {
#pragma GCC unroll 16
    for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
      for (int v = 0; v < kNv; ++v) acc[p][v] = Vec::Zero();
  }
  for (int ky = 0; ky < 3; ++ky)
    for (int kx = 0; kx < 3; ++kx) {
      const float* src = in + ky * row_stride + kx * c;
      const float* wt = w + (ky * 3 + kx) * c * kCo;
      for (int64_t ci = 0; ci < c; ++ci) {
        typename Vec::T wv[kNv];
#pragma GCC unroll 4
        for (int v = 0; v < kNv; ++v) wv[v] = Vec::Load(wt + ci * kCo + kL * v);
#pragma GCC unroll 16
        for (int p = 0; p < P; ++p) {
          const typename Vec::T xb = Vec::Set1(src[p * c + ci]);
#pragma GCC unroll 4
          for (int v = 0; v < kNv; ++v) acc[p][v] = Vec::Fma(xb, wv[v], acc[p][v]);
        }
      }
    }
#pragma GCC unroll 16
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
    for (int v = 0; v < kNv; ++v) Vec::Store(out + p * kCo + kL * v, acc[p][v]);
}

template <typename Vec, int kCo, int kNv, int kC, size_t... Ps>
void TileRemainder(int p, std::index_sequence<Ps...>, const float* in, int64_t row_stride, int64_t c,
                   const float* w, const float* bias, bool accumulate, float* out) {
  (void)((p == static_cast<int>(Ps) + 1 &&
          (Tile<Vec, kCo, kNv, static_cast<int>(Ps) + 1, kC>(in, row_stride, c, w, bias, accumulate, out), true)) ||
         ...);
}

template <int kCo, int kC>
void DirectConvImpl(const ConvGeom& gm, const float* pad, const float* w, const float* bias, bool accumulate,
                    float* out) {
  using Vec = typename Plan<kCo>::VT;
  constexpr int kNv = Plan<kCo>::kNv, kPassChannels = kNv * Vec::kLanes;
  constexpr int kPasses = kCo / kPassChannels, kP = Plan<kCo>::kP;
  static_assert(kCo % kPassChannels == 0);
  const int64_t wp = gm.w + 2, row_stride = wp * gm.c;
  const bool split = static_cast<double>(gm.pixels()) * static_cast<double>(gm.k() * kCo) >= kMinParallelMacs;
  // Tiles of equal width where one divides the row (48 = 4 x 12 beats 3 x 14 + 6).
  int64_t tile = kP;
  for (int64_t p = kP; p >= (kP * 2) / 3; --p)
    if (gm.w % p == 0) {
      tile = p;
      break;
    }
  internal::ParallelFor(gm.n, split, [&](int, int64_t n0, int64_t n1) {
    for (int64_t n = n0; n < n1; ++n)
      for (int64_t y = 0; y < gm.h; ++y) {
        const float* in_row = pad + (n * (gm.h + 2) + y) * row_stride;
        float* out_row = out + (n * gm.h + y) * gm.w * kCo;
        for (int64_t x = 0; x < gm.w; x += tile) {
          const int p = static_cast<int>(std::min<int64_t>(tile, gm.w - x));
          for (int pass = 0; pass < kPasses; ++pass) {
            const int64_t co0 = int64_t{pass} * kPassChannels;
            TileRemainder<Vec, kCo, kNv, kC>(p, std::make_index_sequence<kP>{}, in_row + x * gm.c, row_stride, gm.c,
                                        w + co0, bias != nullptr ? bias + co0 : nullptr, accumulate,
                                        out_row + x * kCo + co0);
          }
        }
      }
  });
}

void DirectConv(const ConvGeom& gm, const float* pad, const float* w, const float* bias, bool accumulate,
                float* out) {
  // The solver's channel counts (RGB, 8, 16, 32) get compile-time kernels.
  const int kc = gm.c == 3 || gm.c == 8 || gm.c == 16 || gm.c == 32 ? static_cast<int>(gm.c) : 0;
  SSC_CHECK_MSG(gm.cout == 8 || gm.cout % 16 == 0, "direct conv needs Cout in {8,16,32,48,64}");
  switch (gm.cout * 100 + kc) {
    case 803: DirectConvImpl<8, 3>(gm, pad, w, bias, accumulate, out); break;
    case 808: DirectConvImpl<8, 8>(gm, pad, w, bias, accumulate, out); break;
    case 816: DirectConvImpl<8, 16>(gm, pad, w, bias, accumulate, out); break;
    case 832: DirectConvImpl<8, 32>(gm, pad, w, bias, accumulate, out); break;
    case 800: DirectConvImpl<8, 0>(gm, pad, w, bias, accumulate, out); break;
    case 1603: DirectConvImpl<16, 3>(gm, pad, w, bias, accumulate, out); break;
    case 1608: DirectConvImpl<16, 8>(gm, pad, w, bias, accumulate, out); break;
    case 1616: DirectConvImpl<16, 16>(gm, pad, w, bias, accumulate, out); break;
    case 1632: DirectConvImpl<16, 32>(gm, pad, w, bias, accumulate, out); break;
    case 3203: DirectConvImpl<32, 3>(gm, pad, w, bias, accumulate, out); break;
    case 3216: DirectConvImpl<32, 16>(gm, pad, w, bias, accumulate, out); break;
    case 3232: DirectConvImpl<32, 32>(gm, pad, w, bias, accumulate, out); break;
    case 1600: DirectConvImpl<16, 0>(gm, pad, w, bias, accumulate, out); break;
    case 3200: case 3208: DirectConvImpl<32, 0>(gm, pad, w, bias, accumulate, out); break;
    case 4800: case 4803: case 4808: case 4816: case 4832: DirectConvImpl<48, 0>(gm, pad, w, bias, accumulate, out); break;
    case 6400: case 6403: case 6408: case 6416: case 6432: DirectConvImpl<64, 0>(gm, pad, w, bias, accumulate, out); break;
    default: SSC_CHECK_MSG(false, "direct conv needs Cout in {8,16,32,48,64}");
  }
}

// acc[g] += pad[y+ky, x + (j0+g)/C, (j0+g)%C] * dY[y, x, pass channels] over a block of
// image rows; pad, dy and dw point at the block's first row, the pass's first channel and
// dW row ky*3C + j0.
template <typename Vec, int kCo, int kNv, int G>
inline void WGradTile(const float* pad, int64_t pad_row, int64_t c, const float* dy, int64_t dy_row, int64_t w,
                      int64_t rows, float* dw) {
  constexpr int kL = Vec::kLanes;
  typename Vec::T acc[G][kNv];
#pragma GCC unroll 32
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 4
    for (int v = 0; v < kNv; ++v) acc[g][v] = Vec::Zero();
  for (int64_t r = 0; r < rows; ++r) {
    const float* pr = pad + r * pad_row;
    const float* dr = dy + r * dy_row;
    for (int64_t x = 0; x < w; ++x) {
      typename Vec::T dv[kNv];
#pragma GCC unroll 4
      for (int v = 0; v < kNv; ++v) dv[v] = Vec::Load(dr + x * kCo + kL * v);
      const float* px = pr + x * c;
#pragma GCC unroll 32
      for (int g = 0; g < G; ++g) {
        const typename Vec::T xb = Vec::Set1(px[g]);
#pragma GCC unroll 4
        for (int v = 0; v < kNv; ++v) acc[g][v] = Vec::Fma(xb, dv[v], acc[g][v]);
      }
    }
  }
#pragma GCC unroll 32
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 4
    for (int v = 0; v < kNv; ++v) {
      float* d = dw + g * kCo + kL * v;
      Vec::Store(d, Vec::Add(Vec::Load(d), acc[g][v]));
    }
}

template <typename Vec, int kCo, int kNv, size_t... Gs>
void WGradRemainder(int g, std::index_sequence<Gs...>, const float* pad, int64_t pad_row, int64_t c, const float* dy,
                    int64_t dy_row, int64_t w, int64_t rows, float* dw) {
  (void)((g == static_cast<int>(Gs) + 1 &&
          (WGradTile<Vec, kCo, kNv, static_cast<int>(Gs) + 1>(pad, pad_row, c, dy, dy_row, w, rows, dw), true)) ||
         ...);
}

template <int kCo>
void WGradImpl(const ConvGeom& gm, int64_t n0, int64_t n1, const float* pad, const float* dy, float* dw) {
  using Vec = typename Plan<kCo>::VT;
  constexpr int kNv = Plan<kCo>::kNv, kPassChannels = kNv * Vec::kLanes;
  constexpr int kPasses = kCo / kPassChannels, kG = Plan<kCo>::kG;
  const int64_t c = gm.c, wp = gm.w + 2, pad_row = wp * c, dy_row = gm.w * kCo, span = 3 * c;
  // Image rows per block: ~512 pixels, so the block's dY and input rows stay in cache.
  const int64_t block = std::max<int64_t>(1, 512 / std::max<int64_t>(gm.w, 1));
  for (int64_t n = n0; n < n1; ++n)
    for (int64_t y0 = 0; y0 < gm.h; y0 += block) {
      const int64_t rows = std::min(block, gm.h - y0);
      const float* dyb = dy + (n * gm.h + y0) * dy_row;
      for (int ky = 0; ky < 3; ++ky) {
        const float* pb = pad + (n * (gm.h + 2) + y0 + ky) * pad_row;
        float* dwk = dw + ky * span * kCo;
        for (int pass = 0; pass < kPasses; ++pass) {
          const int64_t co0 = int64_t{pass} * kPassChannels;
          int64_t j = 0;
          for (; j + kG <= span; j += kG)
            WGradTile<Vec, kCo, kNv, kG>(pb + j, pad_row, c, dyb + co0, dy_row, gm.w, rows, dwk + j * kCo + co0);
          if (j < span)
            WGradRemainder<Vec, kCo, kNv>(static_cast<int>(span - j), std::make_index_sequence<kG - 1>{}, pb + j, pad_row,
                                     c, dyb + co0, dy_row, gm.w, rows, dwk + j * kCo + co0);
        }
      }
    }
}

void ConvWGrad(const ConvGeom& gm, int64_t n0, int64_t n1, const float* pad, const float* dy, float* dw) {
  switch (gm.cout) {
    case 8: WGradImpl<8>(gm, n0, n1, pad, dy, dw); break;
    case 16: WGradImpl<16>(gm, n0, n1, pad, dy, dw); break;
    case 32: WGradImpl<32>(gm, n0, n1, pad, dy, dw); break;
    case 48: WGradImpl<48>(gm, n0, n1, pad, dy, dw); break;
    case 64: WGradImpl<64>(gm, n0, n1, pad, dy, dw); break;
    default: SSC_CHECK_MSG(false, "direct conv needs Cout in {8,16,32,48,64}");
  }
}

constexpr Table kTable{static_cast<Isa>(SSC_NN_KERNEL_ISA), &Gemm, &Tanh, &Logistic, &DirectConv, &ConvWGrad};
#else
constexpr Table kTable{static_cast<Isa>(SSC_NN_KERNEL_ISA), &Gemm, &Tanh, &Logistic, nullptr, nullptr};
#endif

}  // namespace
}  // namespace ssc::nn::kernels::SSC_NN_KERNEL_NS

extern "C" const ssc::nn::kernels::Table* SSC_NN_KERNEL_ENTRY() { return &ssc::nn::kernels::SSC_NN_KERNEL_NS::kTable; }
