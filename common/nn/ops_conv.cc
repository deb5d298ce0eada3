// Convolution and pooling over NHWC images.
//
// Conv2d3x3 has two paths:
// - direct (the avx2 and avx512 kernel paths, kernels.h; Cout 8 or a multiple of 16 up to 64): the
//   input is copied once into a zero-padded [N, H+2, W+2, C] buffer and the kernel runs
//   register tiles over it, no im2col. The input gradient is the same kernel run over the
//   padded output gradient with flipped, transposed weights; the weight gradient a
//   register-tiled kernel over the padded input and the output gradient.
// - im2col + GEMM otherwise (and on the plain path), in chunks of output pixels so the column
//   buffer stays in cache: cols [P, 9*C] x w [9*C, Cout] = out [P, Cout] (NHWC rows).
#include <algorithm>
#include <cstring>
#include <limits>
#include <utility>

#include "common/nn/kernels.h"
#include "common/nn/ops.h"
#include "common/nn/parallel.h"

namespace ssc::nn {
namespace {

using kernels::ConvGeom;

// Below this many multiply-adds a conv's weight gradient runs on one thread (thread start-up
// would dominate); the kernels use the same threshold for the forward.
constexpr double kMinParallelMacs = 2e7;

// Output pixels per im2col chunk.
constexpr int64_t kChunkPixels = 512;

// out[rows, n] (+)= a[rows, k] b[k, n] (all row-major, contiguous).
void Gemm(int64_t rows, int64_t n, int64_t k, const float* a, bool trans_a, const float* b, bool trans_b,
          bool accumulate, float* out) {
  kernels::Active().gemm(trans_a, trans_b, rows, n, k, a, trans_a ? rows : k, b, trans_b ? k : n, accumulate, out, n);
}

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


bool UseDirect(int64_t cout) {
  return kernels::Active().direct_conv != nullptr && (cout == 8 || (cout % 16 == 0 && cout >= 16 && cout <= 64));
}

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

// Threads other than the first accumulate into zeroed scratch copies, summed at the end.
void WGrad(Graph& g, const ConvGeom& gm, const float* pad, const float* dy, float* dw) {
  const int64_t size = gm.k() * gm.cout;
  const bool split = static_cast<double>(gm.pixels()) * static_cast<double>(size) >= kMinParallelMacs;
  const int parts = internal::Parts(gm.n, split);
  float* scratch = parts > 1 ? g.arena().Scratch(3, (parts - 1) * size) : nullptr;
  if (scratch) std::memset(scratch, 0, static_cast<size_t>((parts - 1) * size) * sizeof(float));
  internal::ParallelFor(gm.n, split, [&](int part, int64_t n0, int64_t n1) {
    kernels::Active().conv_wgrad(gm, n0, n1, pad, dy, part == 0 ? dw : scratch + (part - 1) * size);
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
      kernels::Active().direct_conv({gm.n, gm.h, gm.w, co, c}, gpad, wf, nullptr, /*accumulate=*/!g.GradForAssign(x),
                                    x.grad);
      return;
    }
    // Through the fused ReLU: dX = [x > 0] * conv(dY).
    const int64_t size = x.shape.size();
    float* tmp = g.arena().Scratch(4, size);
    kernels::Active().direct_conv({gm.n, gm.h, gm.w, co, c}, gpad, wf, nullptr, /*accumulate=*/false, tmp);
    // tmp[i] is read unconditionally: with the load inside the select GCC kept a branch per
    // element (not vectorised, mispredicted), ~5% of the location net's training step (perf).
    const float* __restrict xv = x.value;
    const float* __restrict conv = tmp;
    float* __restrict dx = x.grad;
    if (g.GradForAssign(x)) {
      for (int64_t i = 0; i < size; ++i) {
        const float d = conv[i];
        dx[i] = xv[i] > 0.f ? d : 0.f;
      }
    } else {
      for (int64_t i = 0; i < size; ++i) {
        const float d = conv[i];
        dx[i] += xv[i] > 0.f ? d : 0.f;
      }
    }
    return;
  }
  // Few input channels (e.g. RGB): dcols = dY w^T, scattered back.
  g.EnsureGrad(x);
  float* dcols = g.arena().AllocFloats(std::min(gm.pixels(), kChunkPixels) * gm.k());
  for (int64_t p0 = 0; p0 < gm.pixels(); p0 += kChunkPixels) {
    const int64_t p1 = std::min(gm.pixels(), p0 + kChunkPixels), rows = p1 - p0;
    Gemm(rows, gm.k(), co, n.grad + p0 * co, false, w.value, /*trans_b=*/true, /*accumulate=*/false, dcols);
    Col2ImAdd(gm, dcols, p0, p1, x.grad);
  }
}

// db[o] += sum over the pixels of dy[p, o], in kSets interleaved partial sums: one running
// sum is a chain of dependent adds through db, and made the first 8-channel conv's bias
// gradient (86k pixels) ~4% of the location net's training step (perf).
template <int kCo, int kSets>
void BiasGrad(const float* __restrict dy, int64_t pixels, float* __restrict db) {
  float acc[kSets][kCo] = {};
  int64_t p = 0;
  for (; p + kSets <= pixels; p += kSets)
    for (int s = 0; s < kSets; ++s)
      for (int o = 0; o < kCo; ++o) acc[s][o] += dy[(p + s) * kCo + o];
  for (; p < pixels; ++p)
    for (int o = 0; o < kCo; ++o) acc[0][o] += dy[p * kCo + o];
  for (int s = 0; s < kSets; ++s)
    for (int o = 0; o < kCo; ++o) db[o] += acc[s][o];
}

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
    if (gm.cout == 8) {
      BiasGrad<8, 4>(n.grad, pixels, b.grad);
    } else if (gm.cout == 16) {
      BiasGrad<16, 2>(n.grad, pixels, b.grad);
    } else {
      // Row by row (a column-wise Eigen sum over a row-major matrix strides badly).
      float* __restrict db = b.grad;
      const float* __restrict dy = n.grad;
      for (int64_t p = 0; p < pixels; ++p)
        for (int64_t o = 0; o < gm.cout; ++o) db[o] += dy[p * gm.cout + o];
    }
  }
  if (!x.requires_grad && !w.requires_grad) return;
  if (n.iparam[0] == 1) {
    DirectConvBw(g, n, x, w, gm);
    return;
  }
  if (x.requires_grad) g.EnsureGrad(x);
  float* cols = n.aux;
  float* dcols = x.requires_grad ? g.arena().AllocFloats(std::min(pixels, kChunkPixels) * k) : nullptr;
  for (int64_t p0 = 0; p0 < pixels; p0 += kChunkPixels) {
    const int64_t p1 = std::min(pixels, p0 + kChunkPixels), rows = p1 - p0;
    const float* dy = n.grad + p0 * gm.cout;
    if (w.requires_grad) {
      Im2Col(gm, x.value, p0, p1, cols);
      // dW [k, Cout] += cols^T dY: as Gemm's out [k, Cout] = cols^T [k, rows] x dY [rows, Cout].
      kernels::Active().gemm(true, false, k, gm.cout, rows, cols, k, dy, gm.cout, true, w.grad, gm.cout);
    }
    if (x.requires_grad) {
      Gemm(rows, k, gm.cout, dy, false, w.value, /*trans_b=*/true, /*accumulate=*/false, dcols);
      Col2ImAdd(gm, dcols, p0, p1, x.grad);
    }
  }
}

// dst = max(dst, src) and am = the index of the max, element-wise over c channels; src[j]
// is input element base + j. Written with a mask so that GCC vectorises it: the ternary form
// compiled to a compare-and-branch per element (control flow in the loop), mispredicted on
// real activations, and made max-pooling 20% of the location net's training step (perf).
void MaxWithArg(const float* __restrict src, int32_t base, int32_t c, float* __restrict dst, int32_t* __restrict am) {
  for (int32_t j = 0; j < c; ++j) {
    const float v = src[j], old = dst[j];
    const int32_t take = -static_cast<int32_t>(v > old);  // all ones where src wins
    am[j] = (take & (base + j)) | (~take & am[j]);
    dst[j] = v > old ? v : old;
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
  if (UseDirect(gm.cout)) {
    // The padded input is scratch: the backward pads again rather than keep a copy per conv.
    float* pad = g.arena().Scratch(0, gm.n * (gm.h + 2) * (gm.w + 2) * gm.c);
    g.node(y).iparam[0] = 1;
    g.node(y).iparam[1] = relu_input ? 1 : 0;
    PadInput(gm, x.data(), pad, relu_input);
    kernels::Active().direct_conv(gm, pad, w.data(), b.data(), /*accumulate=*/false, y.data());
    return y;
  }
  float* cols = g.arena().AllocFloats(std::min(pixels, kChunkPixels) * k);
  g.node(y).aux = cols;
  const float* bias = b.data();
  for (int64_t p0 = 0; p0 < pixels; p0 += kChunkPixels) {
    const int64_t p1 = std::min(pixels, p0 + kChunkPixels), rows = p1 - p0;
    Im2Col(gm, x.data(), p0, p1, cols);
    float* out = y.data() + p0 * gm.cout;
    Gemm(rows, gm.cout, k, cols, false, w.data(), false, /*accumulate=*/false, out);
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t o = 0; o < gm.cout; ++o) out[r * gm.cout + o] += bias[o];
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
            if (first) {  // a loop, not a memcpy call per output pixel of 8-16 channels
              for (int64_t j = 0; j < c; ++j) dst[j] = src[j];
              if (am)
                for (int64_t j = 0; j < c; ++j) am[j] = static_cast<int32_t>(base + j);
              first = false;
              continue;
            }
            if (am) {
              MaxWithArg(src, static_cast<int32_t>(base), static_cast<int32_t>(c), dst, am);
            } else {
              for (int64_t j = 0; j < c; ++j) dst[j] = std::max(dst[j], src[j]);
            }
          }
      }
  return y;
}

}  // namespace ssc::nn
