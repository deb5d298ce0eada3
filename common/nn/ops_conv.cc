// Convolution and pooling over NHWC images.
//
// Conv2d3x3 is an im2col + GEMM done in chunks of output pixels, so that the column buffer
// of a chunk stays in cache: cols [P, 9*C] x w [9*C, Cout] = out [P, Cout] (NHWC rows).
#include <algorithm>
#include <cstring>
#include <limits>

#include "common/nn/ops.h"

namespace ssc::nn {
namespace {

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

// inputs: x, w, b. aux: column scratch [kChunkPixels, 9C].
void Conv2dBw(Graph& g, Node& n) {
  Node& x = g.node(n.inputs[0]);
  Node& w = g.node(n.inputs[1]);
  Node& b = g.node(n.inputs[2]);
  const ConvGeom gm = GeomOf(x.shape, w.shape);
  const int64_t k = gm.k(), pixels = gm.pixels();
  if (b.requires_grad) {
    Eigen::Map<Eigen::RowVectorXf> db(b.grad, gm.cout);
    db += ConstMatrixMap(n.grad, pixels, gm.cout).colwise().sum();
  }
  if (!x.requires_grad && !w.requires_grad) return;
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
  const int64_t size = n.shape.size();
  for (int64_t i = 0; i < size; ++i) x.grad[n.iaux[i]] += n.grad[i];
}

}  // namespace

Tensor Conv2d3x3(Tensor x, Tensor w, Tensor b) {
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
  Tensor y = g.NewNode(x.shape().WithDim(3, gm.cout), {x, w, b}, &Conv2dBw);
  const int64_t k = gm.k(), pixels = gm.pixels();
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
            for (int64_t j = 0; j < c; ++j)
              if (src[j] > dst[j]) {
                dst[j] = src[j];
                if (am) am[j] = static_cast<int32_t>(base + j);
              }
          }
      }
  return y;
}

}  // namespace ssc::nn
