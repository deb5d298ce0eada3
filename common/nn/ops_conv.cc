// Convolution and pooling over NHWC images.
//
// Conv2d3x3 has two paths:
// - direct (AVX-512, Cout a multiple of 16 up to 64): the input is copied once into a
//   zero-padded [N, H+2, W+2, C] buffer; a register tile of P output pixels x Cout channels
//   accumulates over the 9 taps and C input channels (broadcast input x weight row), no
//   im2col. The input gradient is the same kernel run over the padded output gradient with
//   flipped, transposed weights; the weight gradient is 9 GEMMs (one per tap) of shifted
//   views of the padded input against the output gradient laid out on the same padded grid.
// - im2col + GEMM otherwise, in chunks of output pixels so the column buffer stays in cache:
//   cols [P, 9*C] x w [9*C, Cout] = out [P, Cout] (NHWC rows).
#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

#if defined(__AVX512F__)
#include <immintrin.h>
#define SSC_NN_DIRECT_CONV 1
#else
#define SSC_NN_DIRECT_CONV 0
#endif

#include "common/nn/ops.h"
#include "common/nn/parallel.h"

namespace ssc::nn {
namespace {

// Below this many multiply-adds a conv runs on one thread (thread start-up would dominate).
constexpr double kMinParallelMacs = 2e7;

// Output pixels per im2col chunk.
constexpr int64_t kChunkPixels = 512;

struct ConvGeom {
  int64_t n, h, w, c, cout;
  int64_t pixels() const { return n * h * w; }
  int64_t k() const { return 9 * c; }
};

ConvGeom GeomOf(const Shape& x, const Shape& w) {
  return {x.dim(0), x.dim(1), x.dim(2), x.dim(3), w.dim(1)};
}

// cols[p - p0, (ky*3+kx)*C + c] = x[n, y+ky-1, x+kx-1, c] (0 outside).
void Im2Col(const ConvGeom& gm, const float* x, int64_t p0, int64_t p1, float* cols) {
  const int64_t c = gm.c, k = gm.k();
  const size_t row_bytes = static_cast<size_t>(c) * sizeof(float);
  for (int64_t p = p0; p < p1; ++p) {
    const int64_t ix = p % gm.w, iy = (p / gm.w) % gm.h, in = p / (gm.w * gm.h);
    float* dst = cols + (p - p0) * k;
    for (int ky = 0; ky < 3; ++ky) {
      const int64_t yy = iy + ky - 1;
      for (int kx = 0; kx < 3; ++kx, dst += c) {
        const int64_t xx = ix + kx - 1;
        if (yy < 0 || yy >= gm.h || xx < 0 || xx >= gm.w) {
          std::memset(dst, 0, row_bytes);
        } else {
          std::memcpy(dst, x + ((in * gm.h + yy) * gm.w + xx) * c, row_bytes);
        }
      }
    }
  }
}

// dx[n, y+ky-1, x+kx-1, c] += dcols[p - p0, (ky*3+kx)*C + c].
void Col2ImAdd(const ConvGeom& gm, const float* dcols, int64_t p0, int64_t p1, float* dx) {
  const int64_t c = gm.c, k = gm.k();
  for (int64_t p = p0; p < p1; ++p) {
    const int64_t ix = p % gm.w, iy = (p / gm.w) % gm.h, in = p / (gm.w * gm.h);
    const float* src = dcols + (p - p0) * k;
    for (int ky = 0; ky < 3; ++ky) {
      const int64_t yy = iy + ky - 1;
      for (int kx = 0; kx < 3; ++kx, src += c) {
        const int64_t xx = ix + kx - 1;
        if (yy < 0 || yy >= gm.h || xx < 0 || xx >= gm.w) continue;
        float* d = dx + ((in * gm.h + yy) * gm.w + xx) * c;
        for (int64_t j = 0; j < c; ++j) d[j] += src[j];
      }
    }
  }
}


#if SSC_NN_DIRECT_CONV
bool UseDirect(int64_t cout) { return cout % 16 == 0 && cout >= 16 && cout <= 64; }

// x [N,H,W,C] -> pad [N,H+2,W+2,C] with a zero border (and max(x, 0) inside with relu).
void PadInput(const ConvGeom& gm, const float* x, float* pad, bool relu = false) {
  const int64_t wp = gm.w + 2, c = gm.c;
  const size_t pixel = static_cast<size_t>(c) * sizeof(float);
  for (int64_t n = 0; n < gm.n; ++n)
    for (int64_t yp = 0; yp < gm.h + 2; ++yp) {
      float* row = pad + (n * (gm.h + 2) + yp) * wp * c;
      if (yp == 0 || yp == gm.h + 1) {
        std::memset(row, 0, wp * pixel);
        continue;
      }
      std::memset(row, 0, pixel);
      const float* src = x + (n * gm.h + yp - 1) * gm.w * c;
      if (relu) {
        for (int64_t i = 0; i < gm.w * c; ++i) row[c + i] = std::max(src[i], 0.f);
      } else {
        std::memcpy(row + c, src, gm.w * pixel);
      }
      std::memset(row + (gm.w + 1) * c, 0, pixel);
    }
}

// A register tile: P output pixels x 16V channels. `in` is the tile's top-left input pixel
// in the padded image, `row_stride` the padded row length in floats. The tile starts from the
// bias if there is one, else from `out` (accumulate) or from zero.
// kC > 0 fixes the input channel count at compile time, so that every pixel's input is a
// constant offset from one pointer (otherwise P pointers compete for the registers).
template <int V, int P, int kC>
inline void Tile(const float* in, int64_t row_stride, int64_t c_runtime, const float* w, const float* bias,
                 bool accumulate, float* out) {
  constexpr int kCo = 16 * V;
  const int64_t c = kC > 0 ? kC : c_runtime;
  __m512 acc[P][V];
  if (bias != nullptr) {
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) {
      const __m512 b = _mm512_loadu_ps(bias + 16 * v);
#pragma GCC unroll 16
      for (int p = 0; p < P; ++p) acc[p][v] = b;
    }
  } else if (accumulate) {
#pragma GCC unroll 16
    for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
      for (int v = 0; v < V; ++v) acc[p][v] = _mm512_loadu_ps(out + p * kCo + 16 * v);
  } else {
#pragma GCC unroll 16
    for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
      for (int v = 0; v < V; ++v) acc[p][v] = _mm512_setzero_ps();
  }
  for (int ky = 0; ky < 3; ++ky)
    for (int kx = 0; kx < 3; ++kx) {
      const float* src = in + ky * row_stride + kx * c;
      const float* wt = w + (ky * 3 + kx) * c * kCo;
      for (int64_t ci = 0; ci < c; ++ci) {
        __m512 wv[V];
#pragma GCC unroll 4
        for (int v = 0; v < V; ++v) wv[v] = _mm512_loadu_ps(wt + ci * kCo + 16 * v);
#pragma GCC unroll 16
        for (int p = 0; p < P; ++p) {
          const __m512 xb = _mm512_set1_ps(src[p * c + ci]);
#pragma GCC unroll 4
          for (int v = 0; v < V; ++v) acc[p][v] = _mm512_fmadd_ps(xb, wv[v], acc[p][v]);
        }
      }
    }
#pragma GCC unroll 16
  for (int p = 0; p < P; ++p)
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) _mm512_storeu_ps(out + p * kCo + 16 * v, acc[p][v]);
}

// Pixels per tile: as many accumulators as the 32 vector registers allow.
template <int V>
constexpr int kTilePixels = V == 1 ? 14 : (V == 2 ? 12 : (V == 3 ? 8 : 6));

template <int V, int kC, size_t... Ps>
void TileRemainder(int p, std::index_sequence<Ps...>, const float* in, int64_t row_stride, int64_t c,
                   const float* w, const float* bias, bool accumulate, float* out) {
  (void)((p == static_cast<int>(Ps) + 1 &&
          (Tile<V, static_cast<int>(Ps) + 1, kC>(in, row_stride, c, w, bias, accumulate, out), true)) ||
         ...);
}

template <int V, int kC>
void DirectConvImpl(const ConvGeom& gm, const float* pad, const float* w, const float* bias, bool accumulate,
                    float* out) {
  constexpr int kP = kTilePixels<V>;
  constexpr int64_t kCo = 16 * V;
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
          TileRemainder<V, kC>(p, std::make_index_sequence<kP>{}, in_row + x * gm.c, row_stride, gm.c, w, bias,
                           accumulate, out_row + x * kCo);
        }
      }
  });
}

// out [N,H,W,Cout] = bias + conv of the padded input with w [9*C, Cout]; without a bias
// out = conv, or out += conv when accumulating.
void DirectConv(const ConvGeom& gm, const float* pad, const float* w, const float* bias, float* out,
                bool accumulate = false) {
  // The solver's channel counts (RGB, 16, 32) get compile-time kernels.
  const int kc = gm.c == 3 || gm.c == 16 || gm.c == 32 ? static_cast<int>(gm.c) : 0;
  switch (gm.cout / 16 * 100 + kc) {
    case 103: DirectConvImpl<1, 3>(gm, pad, w, bias, accumulate, out); break;
    case 116: DirectConvImpl<1, 16>(gm, pad, w, bias, accumulate, out); break;
    case 132: DirectConvImpl<1, 32>(gm, pad, w, bias, accumulate, out); break;
    case 203: DirectConvImpl<2, 3>(gm, pad, w, bias, accumulate, out); break;
    case 216: DirectConvImpl<2, 16>(gm, pad, w, bias, accumulate, out); break;
    case 232: DirectConvImpl<2, 32>(gm, pad, w, bias, accumulate, out); break;
    case 100: DirectConvImpl<1, 0>(gm, pad, w, bias, accumulate, out); break;
    case 200: DirectConvImpl<2, 0>(gm, pad, w, bias, accumulate, out); break;
    case 300: case 303: case 316: case 332: DirectConvImpl<3, 0>(gm, pad, w, bias, accumulate, out); break;
    case 400: case 403: case 416: case 432: DirectConvImpl<4, 0>(gm, pad, w, bias, accumulate, out); break;
    default: SSC_CHECK_MSG(false, "direct conv needs Cout in {16,32,48,64}");
  }
}

// Weight-gradient tile: dW rows [ky*3C + j0, +G) (+= over a block of image rows), i.e. the
// (kx, c) pairs j0..j0+G of one kernel row ky, which are contiguous both in dW and in the
// padded input. acc[g] += pad[y+ky, x + (j0+g)/C, (j0+g)%C] * dY[y, x, :].
template <int V, int G>
inline void WGradTile(const float* pad, int64_t pad_row, int64_t c, const float* dy, int64_t dy_row, int64_t w,
                      int64_t rows, float* dw) {
  constexpr int kCo = 16 * V;
  __m512 acc[G][V];
#pragma GCC unroll 32
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) acc[g][v] = _mm512_setzero_ps();
  for (int64_t r = 0; r < rows; ++r) {
    const float* pr = pad + r * pad_row;
    const float* dr = dy + r * dy_row;
    for (int64_t x = 0; x < w; ++x) {
      __m512 dv[V];
#pragma GCC unroll 4
      for (int v = 0; v < V; ++v) dv[v] = _mm512_loadu_ps(dr + x * kCo + 16 * v);
      const float* px = pr + x * c;
#pragma GCC unroll 32
      for (int g = 0; g < G; ++g) {
        const __m512 xb = _mm512_set1_ps(px[g]);
#pragma GCC unroll 4
        for (int v = 0; v < V; ++v) acc[g][v] = _mm512_fmadd_ps(xb, dv[v], acc[g][v]);
      }
    }
  }
#pragma GCC unroll 32
  for (int g = 0; g < G; ++g)
#pragma GCC unroll 4
    for (int v = 0; v < V; ++v) {
      float* d = dw + g * kCo + 16 * v;
      _mm512_storeu_ps(d, _mm512_add_ps(_mm512_loadu_ps(d), acc[g][v]));
    }
}

template <int V>
constexpr int kWGradRows = 24 / V;

template <int V, size_t... Gs>
void WGradRemainder(int g, std::index_sequence<Gs...>, const float* pad, int64_t pad_row, int64_t c, const float* dy,
                    int64_t dy_row, int64_t w, int64_t rows, float* dw) {
  (void)((g == static_cast<int>(Gs) + 1 &&
          (WGradTile<V, static_cast<int>(Gs) + 1>(pad, pad_row, c, dy, dy_row, w, rows, dw), true)) ||
         ...);
}

// dW [9C, Cout] += sum over the images [n0, n1) of the padded input's 3x3 neighbourhood x dY.
template <int V>
void WGradImpl(const ConvGeom& gm, int64_t n0, int64_t n1, const float* pad, const float* dy, float* dw) {
  constexpr int kG = kWGradRows<V>;
  constexpr int64_t kCo = 16 * V;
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
        int64_t j = 0;
        for (; j + kG <= span; j += kG) WGradTile<V, kG>(pb + j, pad_row, c, dyb, dy_row, gm.w, rows, dwk + j * kCo);
        if (j < span)
          WGradRemainder<V>(static_cast<int>(span - j), std::make_index_sequence<kG - 1>{}, pb + j, pad_row, c, dyb,
                            dy_row, gm.w, rows, dwk + j * kCo);
      }
    }
}

void WGradRange(const ConvGeom& gm, int64_t n0, int64_t n1, const float* pad, const float* dy, float* dw) {
  switch (gm.cout / 16) {
    case 1: WGradImpl<1>(gm, n0, n1, pad, dy, dw); break;
    case 2: WGradImpl<2>(gm, n0, n1, pad, dy, dw); break;
    case 3: WGradImpl<3>(gm, n0, n1, pad, dy, dw); break;
    case 4: WGradImpl<4>(gm, n0, n1, pad, dy, dw); break;
    default: SSC_CHECK_MSG(false, "direct conv needs Cout in {16,32,48,64}");
  }
}

// Threads other than the first accumulate into zeroed scratch copies, summed at the end.
void WGrad(Graph& g, const ConvGeom& gm, const float* pad, const float* dy, float* dw) {
  const int64_t size = gm.k() * gm.cout;
  const bool split = static_cast<double>(gm.pixels()) * static_cast<double>(size) >= kMinParallelMacs;
  const int parts = internal::Parts(gm.n, split);
  float* scratch = parts > 1 ? g.arena().Scratch(3, (parts - 1) * size) : nullptr;
  if (scratch) std::memset(scratch, 0, static_cast<size_t>((parts - 1) * size) * sizeof(float));
  internal::ParallelFor(gm.n, split, [&](int part, int64_t n0, int64_t n1) {
    WGradRange(gm, n0, n1, pad, dy, part == 0 ? dw : scratch + (part - 1) * size);
  });
  for (int p = 1; p < parts; ++p)
    for (int64_t i = 0; i < size; ++i) dw[i] += scratch[(p - 1) * size + i];
}

// Backward of the direct path.
void DirectConvBw(Graph& g, Node& n, Node& x, Node& w, const ConvGeom& gm) {
  const int64_t wp = gm.w + 2, hp = gm.h + 2, co = gm.cout, c = gm.c;
  const bool relu = n.iparam[1] != 0;
  if (w.requires_grad) {
    float* pad = g.arena().Scratch(0, gm.n * hp * wp * c);
    PadInput(gm, x.value, pad, relu);
    WGrad(g, gm, pad, n.grad, w.grad);
  }
  if (!x.requires_grad) return;
  float* gpad = g.arena().Scratch(1, gm.n * hp * wp * co);  // dY with a zero border
  PadInput({gm.n, gm.h, gm.w, co, 0}, n.grad, gpad);
  if (UseDirect(c)) {
    // dX = conv of the padded dY with wf[(ky,kx), o, c] = w[(2-ky, 2-kx), c, o].
    float* wf = g.arena().Scratch(2, 9 * co * c);
    for (int tap = 0; tap < 9; ++tap)
      for (int64_t o = 0; o < co; ++o)
        for (int64_t ci = 0; ci < c; ++ci) wf[(tap * co + o) * c + ci] = w.value[((8 - tap) * c + ci) * co + o];
    if (!relu) {
      DirectConv({gm.n, gm.h, gm.w, co, c}, gpad, wf, nullptr, x.grad, /*accumulate=*/!g.GradForAssign(x));
      return;
    }
    // Through the fused ReLU: dX = [x > 0] * conv(dY).
    const int64_t size = x.shape.size();
    float* tmp = g.arena().Scratch(4, size);
    DirectConv({gm.n, gm.h, gm.w, co, c}, gpad, wf, nullptr, tmp, /*accumulate=*/false);
    const float* xv = x.value;
    float* dx = x.grad;
    if (g.GradForAssign(x)) {
      for (int64_t i = 0; i < size; ++i) dx[i] = xv[i] > 0.f ? tmp[i] : 0.f;
    } else {
      for (int64_t i = 0; i < size; ++i) dx[i] += xv[i] > 0.f ? tmp[i] : 0.f;
    }
    return;
  }
  // Few input channels (e.g. RGB): dcols = dY w^T, scattered back.
  g.EnsureGrad(x);
  float* dcols = g.arena().AllocFloats(std::min(gm.pixels(), kChunkPixels) * gm.k());
  ConstMatrixMap wm(w.value, gm.k(), co);
  for (int64_t p0 = 0; p0 < gm.pixels(); p0 += kChunkPixels) {
    const int64_t p1 = std::min(gm.pixels(), p0 + kChunkPixels), rows = p1 - p0;
    MatrixMap(dcols, rows, gm.k()).noalias() = ConstMatrixMap(n.grad + p0 * co, rows, co) * wm.transpose();
    Col2ImAdd(gm, dcols, p0, p1, x.grad);
  }
}
#else
bool UseDirect(int64_t) { return false; }
#endif

// inputs: x, w, b. iparam[0]: 1 for the direct path, else im2col
// (aux: column scratch [kChunkPixels, 9C]).
void Conv2dBw(Graph& g, Node& n) {
  Node& x = g.node(n.inputs[0]);
  Node& w = g.node(n.inputs[1]);
  Node& b = g.node(n.inputs[2]);
  if (w.requires_grad) g.EnsureGrad(w);
  if (b.requires_grad) g.EnsureGrad(b);
  const ConvGeom gm = GeomOf(x.shape, w.shape);
  const int64_t k = gm.k(), pixels = gm.pixels();
  if (b.requires_grad) {
    // Row by row (a column-wise Eigen sum over a row-major matrix strides badly).
    float* __restrict db = b.grad;
    const float* __restrict dy = n.grad;
    for (int64_t p = 0; p < pixels; ++p)
      for (int64_t o = 0; o < gm.cout; ++o) db[o] += dy[p * gm.cout + o];
  }
  if (!x.requires_grad && !w.requires_grad) return;
#if SSC_NN_DIRECT_CONV
  if (n.iparam[0] == 1) {
    DirectConvBw(g, n, x, w, gm);
    return;
  }
#endif
  if (x.requires_grad) g.EnsureGrad(x);
  float* cols = n.aux;
  float* dcols = x.requires_grad ? g.arena().AllocFloats(std::min(pixels, kChunkPixels) * k) : nullptr;
  ConstMatrixMap wm(w.value, k, gm.cout);
  for (int64_t p0 = 0; p0 < pixels; p0 += kChunkPixels) {
    const int64_t p1 = std::min(pixels, p0 + kChunkPixels), rows = p1 - p0;
    ConstMatrixMap dy(n.grad + p0 * gm.cout, rows, gm.cout);
    if (w.requires_grad) {
      Im2Col(gm, x.value, p0, p1, cols);
      MatrixMap(w.grad, k, gm.cout).noalias() += ConstMatrixMap(cols, rows, k).transpose() * dy;
    }
    if (x.requires_grad) {
      MatrixMap dc(dcols, rows, k);
      dc.noalias() = dy * wm.transpose();
      Col2ImAdd(gm, dcols, p0, p1, x.grad);
    }
  }
}

// iaux: flat input index of the max of every output element.
void MaxPoolBw(Graph& g, Node& n) {
  Node& x = g.node(n.inputs[0]);
  if (!x.requires_grad) return;
  float* dx = g.EnsureGrad(x);
  const int64_t size = n.shape.size();
  for (int64_t i = 0; i < size; ++i) dx[n.iaux[i]] += n.grad[i];
}

}  // namespace

namespace {

Tensor ConvImpl(Tensor x, Tensor w, Tensor b, bool relu_input) {
  SSC_CHECK_MSG(x.valid() && w.valid() && b.valid(), "conv2d input is an empty Tensor");
  Graph& g = *x.graph();
  SSC_CHECK_MSG(w.graph() == &g && b.graph() == &g, "conv2d inputs belong to different graphs");
  SSC_CHECK_MSG(x.shape().rank() == 4, "conv2d input must be NHWC, got " + x.shape().ToString());
  SSC_CHECK_MSG(w.shape().rank() == 2 && w.dim(0) == 9 * x.dim(3),
                "conv2d weight must be [9*C, Cout] = [" + std::to_string(9 * x.dim(3)) + ", Cout], got " +
                    w.shape().ToString());
  SSC_CHECK_MSG(b.size() == w.dim(1), "conv2d bias " + b.shape().ToString() + " for " + std::to_string(w.dim(1)) +
                                          " output channels");
  const ConvGeom gm = GeomOf(x.shape(), w.shape());
  // The fused ReLU needs the direct kernels for the output and the input gradient.
  if (relu_input && !(UseDirect(gm.cout) && UseDirect(gm.c))) return ConvImpl(Relu(x), w, b, false);
  Tensor y = g.NewNode(x.shape().WithDim(3, gm.cout), {x, w, b}, &Conv2dBw);
  g.node(y).assigns_grads = true;
  const int64_t k = gm.k(), pixels = gm.pixels();
#if SSC_NN_DIRECT_CONV
  if (UseDirect(gm.cout)) {
    // The padded input is scratch: the backward pads again rather than keep a copy per conv.
    float* pad = g.arena().Scratch(0, gm.n * (gm.h + 2) * (gm.w + 2) * gm.c);
    g.node(y).iparam[0] = 1;
    g.node(y).iparam[1] = relu_input ? 1 : 0;
    PadInput(gm, x.data(), pad, relu_input);
    DirectConv(gm, pad, w.data(), b.data(), y.data());
    return y;
  }
#endif
  float* cols = g.arena().AllocFloats(std::min(pixels, kChunkPixels) * k);
  g.node(y).aux = cols;
  ConstMatrixMap wm(w.data(), k, gm.cout);
  Eigen::Map<const Eigen::RowVectorXf> bias(b.data(), gm.cout);
  for (int64_t p0 = 0; p0 < pixels; p0 += kChunkPixels) {
    const int64_t p1 = std::min(pixels, p0 + kChunkPixels), rows = p1 - p0;
    Im2Col(gm, x.data(), p0, p1, cols);
    MatrixMap out(y.data() + p0 * gm.cout, rows, gm.cout);
    out.noalias() = ConstMatrixMap(cols, rows, k) * wm;
    out.rowwise() += bias;
  }
  return y;
}

}  // namespace

Tensor Conv2d3x3(Tensor x, Tensor w, Tensor b) { return ConvImpl(x, w, b, false); }
Tensor ReluConv2d3x3(Tensor x, Tensor w, Tensor b) { return ConvImpl(x, w, b, true); }

Tensor MaxPool3x3s2(Tensor x) {
  SSC_CHECK_MSG(x.valid(), "max-pool input is an empty Tensor");
  Graph& g = *x.graph();
  SSC_CHECK_MSG(x.shape().rank() == 4, "max-pool input must be NHWC, got " + x.shape().ToString());
  const int64_t n = x.dim(0), h = x.dim(1), w = x.dim(2), c = x.dim(3);
  const int64_t ho = (h - 1) / 2 + 1, wo = (w - 1) / 2 + 1;
  Tensor y = g.NewNode(Shape{n, ho, wo, c}, {x}, &MaxPoolBw);
  const bool record = y.requires_grad();
  int32_t* arg = record ? g.arena().AllocInts(y.size()) : nullptr;
  g.node(y).iaux = arg;
  SSC_CHECK_LT(x.size(), static_cast<int64_t>(std::numeric_limits<int32_t>::max()));
  const float* in = x.data();
  float* out = y.data();
  for (int64_t b = 0; b < n; ++b)
    for (int64_t oy = 0; oy < ho; ++oy)
      for (int64_t ox = 0; ox < wo; ++ox) {
        const int64_t o = ((b * ho + oy) * wo + ox) * c;
        float* dst = out + o;
        int32_t* am = record ? arg + o : nullptr;
        bool first = true;
        for (int64_t yy = std::max<int64_t>(0, 2 * oy - 1); yy <= std::min(h - 1, 2 * oy + 1); ++yy)
          for (int64_t xx = std::max<int64_t>(0, 2 * ox - 1); xx <= std::min(w - 1, 2 * ox + 1); ++xx) {
            const int64_t base = ((b * h + yy) * w + xx) * c;
            const float* src = in + base;
            if (first) {
              std::memcpy(dst, src, static_cast<size_t>(c) * sizeof(float));
              if (am)
                for (int64_t j = 0; j < c; ++j) am[j] = static_cast<int32_t>(base + j);
              first = false;
              continue;
            }
            if (am) {
              for (int64_t j = 0; j < c; ++j) {  // branch-free so it vectorises
                const bool gt = src[j] > dst[j];
                dst[j] = gt ? src[j] : dst[j];
                am[j] = gt ? static_cast<int32_t>(base + j) : am[j];
              }
            } else {
              for (int64_t j = 0; j < c; ++j) dst[j] = std::max(dst[j], src[j]);
            }
          }
      }
  return y;
}

}  // namespace ssc::nn
