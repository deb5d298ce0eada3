// Element-wise, broadcasting, shape, reduction, loss and recurrent ops. Every op is a
// forward function and, right below or above it, its backward.
#include "common/nn/eigen.h"  // first: see its comment

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "common/nn/kernels.h"
#include "common/nn/ops.h"

namespace ssc::nn {
namespace {

Graph& G(Tensor t) {
  SSC_CHECK_MSG(t.valid(), "op input is an empty Tensor");
  return *t.graph();
}
void SameGraph(Tensor a, Tensor b) { SSC_CHECK_MSG(a.graph() == b.graph(), "op inputs belong to different graphs"); }
// Input k of n, its gradient (if any) made ready for accumulation.
Node& In(Graph& g, const Node& n, int k) {
  Node& x = g.node(n.inputs[k]);
  if (x.requires_grad) g.EnsureGrad(x);
  return x;
}

// ---------------------------------------------------------------------------------------
// Unary element-wise ops: y = f(x); backward dx += dy * f'(x, y).

template <typename F>
Tensor UnaryForward(Tensor x, BackwardFn bw, F f) {
  Graph& g = G(x);
  Tensor y = g.NewNode(x.shape(), {x}, bw);
  g.node(y).assigns_grads = true;
  const float* a = x.data();
  float* o = y.data();
  const int64_t n = x.size();
  for (int64_t i = 0; i < n; ++i) o[i] = f(a[i]);
  return y;
}

// The same with a vectorised kernel over the whole buffer, for the transcendental ops
// (tanh, logistic): the scalar libm calls were 45% of a setter step (perf, the paper config
// of 2D location finding: expm1f inside tanhf 30%, expf inside the sigmoid 15%).
Tensor UnaryForwardKernel(Tensor x, BackwardFn bw, void (*kernel)(const float*, float*, int64_t)) {
  Graph& g = G(x);
  Tensor y = g.NewNode(x.shape(), {x}, bw);
  g.node(y).assigns_grads = true;
  kernel(x.data(), y.data(), x.size());
  return y;
}

template <typename D>
void UnaryBackward(Graph& g, Node& n, D d) {
  Node& x = g.node(n.inputs[0]);
  if (!x.requires_grad) return;
  const int64_t size = n.shape.size();
  const float* xv = x.value;
  const float* yv = n.value;
  const float* dy = n.grad;
  float* dx = x.grad;
  if (g.GradForAssign(x)) {
    for (int64_t i = 0; i < size; ++i) dx[i] = dy[i] * d(xv[i], yv[i]);
  } else {
    for (int64_t i = 0; i < size; ++i) dx[i] += dy[i] * d(xv[i], yv[i]);
  }
}

inline float StableSigmoid(float x) {
  if (x >= 0.f) return 1.f / (1.f + std::exp(-x));
  const float e = std::exp(x);
  return e / (1.f + e);
}
inline float StableSoftplus(float x) { return std::max(x, 0.f) + std::log1p(std::exp(-std::abs(x))); }

void ExpBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float y) { return y; }); }
void LogBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return 1.f / x; }); }
void SqrtBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float y) { return 0.5f / y; }); }
void SquareBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return 2.f * x; }); }
void AbsBw(Graph& g, Node& n) {
  UnaryBackward(g, n, [](float x, float) { return x > 0.f ? 1.f : (x < 0.f ? -1.f : 0.f); });
}
void ReluBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return x > 0.f ? 1.f : 0.f; }); }
void LeakyReluBw(Graph& g, Node& n) {
  const float slope = n.fparam[0];
  UnaryBackward(g, n, [slope](float x, float) { return x > 0.f ? 1.f : slope; });
}
void TanhBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float y) { return 1.f - y * y; }); }
void SigmoidBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float y) { return y * (1.f - y); }); }
void AtanBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return 1.f / (1.f + x * x); }); }
void SoftplusBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return StableSigmoid(x); }); }
void LogSigmoidBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float x, float) { return StableSigmoid(-x); }); }
void ScaleBw(Graph& g, Node& n) {
  const float s = n.fparam[0];
  UnaryBackward(g, n, [s](float, float) { return s; });
}
void AddScalarBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float) { return 1.f; }); }
void ReciprocalBw(Graph& g, Node& n) { UnaryBackward(g, n, [](float, float y) { return -y * y; }); }
void ClipBw(Graph& g, Node& n) {
  const float lo = n.fparam[0], hi = n.fparam[1];
  UnaryBackward(g, n, [lo, hi](float x, float) { return (x >= lo && x <= hi) ? 1.f : 0.f; });
}

// ---------------------------------------------------------------------------------------
// Broadcasting binary ops over [rows, cols]; strides (row, col) per operand are kept in
// iparam[0..3] (a_row, a_col, b_row, b_col).

enum class BinOp { kAdd, kSub, kMul, kDiv, kMin, kMax };

struct Strides {
  int64_t row, col;
};

// Strides of `s` broadcast against the output [rows, cols], or {-1,-1} if it cannot be.
Strides BroadcastStrides(const Shape& s, const Shape& out) {
  const int64_t rows = out.rows(), cols = out.last();
  if (s == out) return {cols, 1};
  if (s.size() == 1) return {0, 0};
  if (s.last() == cols && s.size() == cols) return {0, 1};
  if (s.last() == 1 && s.size() == rows) return {1, 0};
  return {-1, -1};
}

template <BinOp kOp>
inline float Apply(float a, float b) {
  if constexpr (kOp == BinOp::kAdd) return a + b;
  if constexpr (kOp == BinOp::kSub) return a - b;
  if constexpr (kOp == BinOp::kMul) return a * b;
  if constexpr (kOp == BinOp::kDiv) return a / b;
  if constexpr (kOp == BinOp::kMin) return a <= b ? a : b;
  if constexpr (kOp == BinOp::kMax) return a >= b ? a : b;
}
// Partial derivatives (d/da, d/db).
template <BinOp kOp>
inline float DA(float a, float b) {
  if constexpr (kOp == BinOp::kAdd || kOp == BinOp::kSub) return 1.f;
  if constexpr (kOp == BinOp::kMul) return b;
  if constexpr (kOp == BinOp::kDiv) return 1.f / b;
  if constexpr (kOp == BinOp::kMin) return a <= b ? 1.f : 0.f;
  if constexpr (kOp == BinOp::kMax) return a >= b ? 1.f : 0.f;
}
template <BinOp kOp>
inline float DB(float a, float b) {
  if constexpr (kOp == BinOp::kAdd) return 1.f;
  if constexpr (kOp == BinOp::kSub) return -1.f;
  if constexpr (kOp == BinOp::kMul) return a;
  if constexpr (kOp == BinOp::kDiv) return -a / (b * b);
  if constexpr (kOp == BinOp::kMin) return a <= b ? 0.f : 1.f;
  if constexpr (kOp == BinOp::kMax) return a >= b ? 0.f : 1.f;
}

template <BinOp kOp>
void BinaryBw(Graph& g, Node& n) {
  Node& a = g.node(n.inputs[0]);
  Node& b = g.node(n.inputs[1]);
  const int64_t rows = n.shape.rows(), cols = n.shape.last();
  const int64_t ar = n.iparam[0], ac = n.iparam[1], br = n.iparam[2], bc = n.iparam[3];
  const float* av = a.value;
  const float* bv = b.value;
  const float* dy = n.grad;
  float* da = a.requires_grad ? a.grad : nullptr;
  float* db = b.requires_grad ? b.grad : nullptr;
  if (ac == 1 && bc == 1 && ar == cols && br == cols) {  // same shape
    const int64_t size = rows * cols;
    // a and b may be one node: b's flag is taken after a's, so b then accumulates.
    const bool assign_a = da && g.GradForAssign(a);
    const bool assign_b = db && g.GradForAssign(b);
    if (da) {
      if (assign_a) {
        for (int64_t i = 0; i < size; ++i) da[i] = dy[i] * DA<kOp>(av[i], bv[i]);
      } else {
        for (int64_t i = 0; i < size; ++i) da[i] += dy[i] * DA<kOp>(av[i], bv[i]);
      }
    }
    if (db) {
      if (assign_b) {
        for (int64_t i = 0; i < size; ++i) db[i] = dy[i] * DB<kOp>(av[i], bv[i]);
      } else {
        for (int64_t i = 0; i < size; ++i) db[i] += dy[i] * DB<kOp>(av[i], bv[i]);
      }
    }
    return;
  }
  if (da) g.EnsureGrad(a);
  if (db) g.EnsureGrad(b);
  for (int64_t r = 0; r < rows; ++r) {
    const float* dyr = dy + r * cols;
    for (int64_t c = 0; c < cols; ++c) {
      const int64_t ia = r * ar + c * ac, ib = r * br + c * bc;
      if (da) da[ia] += dyr[c] * DA<kOp>(av[ia], bv[ib]);
      if (db) db[ib] += dyr[c] * DB<kOp>(av[ia], bv[ib]);
    }
  }
}

template <BinOp kOp>
Tensor Binary(Tensor a, Tensor b) {
  Graph& g = G(a);
  SameGraph(a, b);
  const Shape sa = a.shape();
  const Shape sb = b.shape();
  const Shape out = sa.size() >= sb.size() ? sa : sb;
  const Strides st_a = BroadcastStrides(sa, out), st_b = BroadcastStrides(sb, out);
  SSC_CHECK_MSG(st_a.row >= 0 && st_b.row >= 0,
                "shapes do not broadcast: " + sa.ToString() + " and " + sb.ToString());
  Tensor y = g.NewNode(out, {a, b}, &BinaryBw<kOp>);
  Node& n = g.node(y);
  n.assigns_grads = true;
  n.iparam[0] = st_a.row;
  n.iparam[1] = st_a.col;
  n.iparam[2] = st_b.row;
  n.iparam[3] = st_b.col;
  const float* av = a.data();
  const float* bv = b.data();
  float* o = y.data();
  const int64_t rows = out.rows(), cols = out.last();
  if (st_a.col == 1 && st_b.col == 1 && st_a.row == cols && st_b.row == cols) {
    const int64_t size = rows * cols;
    for (int64_t i = 0; i < size; ++i) o[i] = Apply<kOp>(av[i], bv[i]);
    return y;
  }
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < cols; ++c)
      o[r * cols + c] = Apply<kOp>(av[r * st_a.row + c * st_a.col], bv[r * st_b.row + c * st_b.col]);
  return y;
}

// ---------------------------------------------------------------------------------------
// Linear algebra.

void MatMulBw(Graph& g, Node& n) {
  Node& a = In(g, n, 0);
  Node& b = In(g, n, 1);
  const int64_t rows = a.shape.rows(), k = a.shape.last(), m = b.shape.last();
  const kernels::Table& kt = kernels::Active();
  // da [rows, k] += dy [rows, m] b^T; db [k, m] += a^T dy.
  if (a.requires_grad) kt.gemm(false, true, rows, k, m, n.grad, m, b.value, m, true, a.grad, k);
  if (b.requires_grad) kt.gemm(true, false, k, m, rows, a.value, k, n.grad, m, true, b.grad, m);
  if (n.num_inputs == 3) {
    Node& bias = In(g, n, 2);
    if (bias.requires_grad) {
      float* __restrict db = bias.grad;
      const float* __restrict d = n.grad;
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t c = 0; c < m; ++c) db[c] += d[r * m + c];
    }
  }
}

Tensor MatMulImpl(Tensor x, Tensor w, const Tensor* bias) {
  Graph& g = G(x);
  SameGraph(x, w);
  SSC_CHECK_EQ(w.shape().rank(), 2);
  const int64_t k = w.dim(0), m = w.dim(1);
  SSC_CHECK_MSG(x.shape().last() == k,
                "matmul shapes " + x.shape().ToString() + " x " + w.shape().ToString() + " do not agree");
  const Shape out = x.shape().rank() == 0 ? Shape{m} : x.shape().WithDim(-1, m);
  Tensor y = bias ? g.NewNode(out, {x, w, *bias}, &MatMulBw) : g.NewNode(out, {x, w}, &MatMulBw);
  const int64_t rows = x.shape().rows();
  float* yv = y.data();
  kernels::Active().gemm(false, false, rows, m, k, x.data(), k, w.data(), m, false, yv, m);
  if (bias) {
    SameGraph(x, *bias);
    SSC_CHECK_MSG(bias->size() == m, "bias " + bias->shape().ToString() + " does not match output width " +
                                         std::to_string(m));
    const float* bv = bias->data();
    for (int64_t r = 0; r < rows; ++r)
      for (int64_t c = 0; c < m; ++c) yv[r * m + c] += bv[c];
  }
  return y;
}

// ---------------------------------------------------------------------------------------
// Shape ops.

// iparam[0] = number of inputs (extra_inputs), iparam[1] = axis (0 or -1).
void ConcatBw(Graph& g, Node& n) {
  const int64_t count = n.iparam[0];
  if (n.iparam[1] == 0) {
    int64_t offset = 0;
    for (int64_t k = 0; k < count; ++k) {
      Node& x = g.node(n.extra_inputs[k]);
      const int64_t size = x.shape.size();
      if (x.requires_grad) g.EnsureGrad(x);
      if (x.requires_grad)
        for (int64_t i = 0; i < size; ++i) x.grad[i] += n.grad[offset + i];
      offset += size;
    }
    return;
  }
  const int64_t rows = n.shape.rows(), cols = n.shape.last();
  int64_t col0 = 0;
  for (int64_t k = 0; k < count; ++k) {
    Node& x = g.node(n.extra_inputs[k]);
    const int64_t w = x.shape.last();
    if (x.requires_grad) g.EnsureGrad(x);
    if (x.requires_grad)
      for (int64_t r = 0; r < rows; ++r)
        for (int64_t c = 0; c < w; ++c) x.grad[r * w + c] += n.grad[r * cols + col0 + c];
    col0 += w;
  }
}

// iparam[0] = start column, last-axis slice.
void SliceLastBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = n.shape.rows(), w = n.shape.last(), cols = x.shape.last(), start = n.iparam[0];
  for (int64_t r = 0; r < rows; ++r)
    for (int64_t c = 0; c < w; ++c) x.grad[r * cols + start + c] += n.grad[r * w + c];
}

// ---------------------------------------------------------------------------------------
// Reductions. iparam[0] = 1 for mean.

void SumBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t size = x.shape.size();
  const float d = n.grad[0] * (n.iparam[0] ? 1.f / static_cast<float>(size) : 1.f);
  for (int64_t i = 0; i < size; ++i) x.grad[i] += d;
}

void SumLastBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = x.shape.rows(), cols = x.shape.last();
  const float scale = n.iparam[0] ? 1.f / static_cast<float>(cols) : 1.f;
  for (int64_t r = 0; r < rows; ++r) {
    const float d = n.grad[r] * scale;
    for (int64_t c = 0; c < cols; ++c) x.grad[r * cols + c] += d;
  }
}

Tensor Reduce(Tensor x, bool mean) {
  Graph& g = G(x);
  Tensor y = g.NewNode(Shape{1}, {x}, &SumBw);
  g.node(y).iparam[0] = mean ? 1 : 0;
  const float* a = x.data();
  const int64_t size = x.size();
  double s = 0.0;
  for (int64_t i = 0; i < size; ++i) s += a[i];
  if (mean) s /= static_cast<double>(std::max<int64_t>(size, 1));
  y.data()[0] = static_cast<float>(s);
  return y;
}

Tensor ReduceLast(Tensor x, bool mean) {
  Graph& g = G(x);
  const Shape out = x.shape().rank() <= 1 ? Shape{1} : x.shape().WithDim(-1, 1);
  Tensor y = g.NewNode(out, {x}, &SumLastBw);
  g.node(y).iparam[0] = mean ? 1 : 0;
  const int64_t rows = x.shape().rows(), cols = x.shape().last();
  const float* a = x.data();
  float* o = y.data();
  for (int64_t r = 0; r < rows; ++r) {
    float s = 0.f;
    for (int64_t c = 0; c < cols; ++c) s += a[r * cols + c];
    o[r] = mean ? s / static_cast<float>(cols) : s;
  }
  return y;
}

// ---------------------------------------------------------------------------------------
// Distributions over the last axis.

// Writes log_softmax of one row.
inline void LogSoftmaxRow(const float* x, int64_t n, float* out) {
  float m = -std::numeric_limits<float>::infinity();
  for (int64_t i = 0; i < n; ++i) m = std::max(m, x[i]);
  double s = 0.0;
  for (int64_t i = 0; i < n; ++i) s += std::exp(static_cast<double>(x[i] - m));
  const float lse = m + static_cast<float>(std::log(s));
  for (int64_t i = 0; i < n; ++i) out[i] = x[i] - lse;
}

void LogSoftmaxBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = n.shape.rows(), cols = n.shape.last();
  for (int64_t r = 0; r < rows; ++r) {
    const float* y = n.value + r * cols;
    const float* dy = n.grad + r * cols;
    float s = 0.f;
    for (int64_t c = 0; c < cols; ++c) s += dy[c];
    for (int64_t c = 0; c < cols; ++c) x.grad[r * cols + c] += dy[c] - std::exp(y[c]) * s;
  }
}

void SoftmaxBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = n.shape.rows(), cols = n.shape.last();
  for (int64_t r = 0; r < rows; ++r) {
    const float* y = n.value + r * cols;
    const float* dy = n.grad + r * cols;
    float s = 0.f;
    for (int64_t c = 0; c < cols; ++c) s += dy[c] * y[c];
    for (int64_t c = 0; c < cols; ++c) x.grad[r * cols + c] += y[c] * (dy[c] - s);
  }
}

// aux holds log_softmax of the logits [rows, cols].
void EntropyBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = x.shape.rows(), cols = x.shape.last();
  for (int64_t r = 0; r < rows; ++r) {
    const float* lp = n.aux + r * cols;
    const float h = n.value[r];
    const float d = n.grad[r];
    // dH/dz_j = -p_j (log p_j + H)
    for (int64_t c = 0; c < cols; ++c) x.grad[r * cols + c] += -d * std::exp(lp[c]) * (lp[c] + h);
  }
}

// aux = log_softmax [rows, cols], iaux = actions [rows].
void LogProbOfBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = x.shape.rows(), cols = x.shape.last();
  for (int64_t r = 0; r < rows; ++r) {
    const float* lp = n.aux + r * cols;
    const float d = n.grad[r];
    float* dx = x.grad + r * cols;
    for (int64_t c = 0; c < cols; ++c) dx[c] -= d * std::exp(lp[c]);
    dx[n.iaux[r]] += d;
  }
}

void GatherBw(Graph& g, Node& n) {
  Node& x = In(g, n, 0);
  if (!x.requires_grad) return;
  const int64_t rows = x.shape.rows(), cols = x.shape.last();
  for (int64_t r = 0; r < rows; ++r) x.grad[r * cols + n.iaux[r]] += n.grad[r];
}

// The shape of a per-row reduction over the last axis: [..., 1], or [1] for a vector.
Shape RowReduced(const Shape& s) { return s.rank() <= 1 ? Shape{1} : s.WithDim(-1, 1); }

int32_t* CopyIndices(Graph& g, std::span<const int32_t> index, int64_t rows, int64_t cols, const char* what) {
  SSC_CHECK_MSG(static_cast<int64_t>(index.size()) == rows,
                std::string(what) + ": " + std::to_string(index.size()) + " indices for " + std::to_string(rows) +
                    " rows");
  int32_t* out = g.arena().AllocInts(rows);
  for (int64_t r = 0; r < rows; ++r) {
    SSC_CHECK_MSG(index[r] >= 0 && index[r] < cols, std::string(what) + ": index " + std::to_string(index[r]) +
                                                       " out of range [0," + std::to_string(cols) + ")");
    out[r] = index[r];
  }
  return out;
}

void SigmoidXentBw(Graph& g, Node& n) {
  Node& z = In(g, n, 0);
  Node& t = In(g, n, 1);
  const int64_t size = n.shape.size();
  if (z.requires_grad)
    for (int64_t i = 0; i < size; ++i) z.grad[i] += n.grad[i] * (StableSigmoid(z.value[i]) - t.value[i]);
  if (t.requires_grad)
    for (int64_t i = 0; i < size; ++i) t.grad[i] -= n.grad[i] * z.value[i];
}

}  // namespace

// --- Public ops ---

Tensor MatMul(Tensor a, Tensor b) {
  SSC_CHECK_EQ(a.shape().rank(), 2);
  return MatMulImpl(a, b, nullptr);
}
Tensor Linear(Tensor x, Tensor w, Tensor b) { return MatMulImpl(x, w, &b); }
Tensor Linear(Tensor x, Tensor w) { return MatMulImpl(x, w, nullptr); }

Tensor Add(Tensor a, Tensor b) { return Binary<BinOp::kAdd>(a, b); }
Tensor Sub(Tensor a, Tensor b) { return Binary<BinOp::kSub>(a, b); }
Tensor Mul(Tensor a, Tensor b) { return Binary<BinOp::kMul>(a, b); }
Tensor Div(Tensor a, Tensor b) { return Binary<BinOp::kDiv>(a, b); }
Tensor Minimum(Tensor a, Tensor b) { return Binary<BinOp::kMin>(a, b); }
Tensor Maximum(Tensor a, Tensor b) { return Binary<BinOp::kMax>(a, b); }

Tensor Scale(Tensor x, float s) {
  Tensor y = UnaryForward(x, &ScaleBw, [s](float v) { return s * v; });
  y.graph()->node(y).fparam[0] = s;
  return y;
}
Tensor AddScalar(Tensor x, float s) { return UnaryForward(x, &AddScalarBw, [s](float v) { return v + s; }); }
Tensor Neg(Tensor x) { return Scale(x, -1.f); }
Tensor Reciprocal(Tensor x) { return UnaryForward(x, &ReciprocalBw, [](float v) { return 1.f / v; }); }
Tensor Clip(Tensor x, float lo, float hi) {
  SSC_CHECK_LE(lo, hi);
  Tensor y = UnaryForward(x, &ClipBw, [lo, hi](float v) { return std::min(std::max(v, lo), hi); });
  Node& n = y.graph()->node(y);
  n.fparam[0] = lo;
  n.fparam[1] = hi;
  return y;
}

Tensor Exp(Tensor x) { return UnaryForward(x, &ExpBw, [](float v) { return std::exp(v); }); }
Tensor Log(Tensor x) { return UnaryForward(x, &LogBw, [](float v) { return std::log(v); }); }
Tensor Sqrt(Tensor x) { return UnaryForward(x, &SqrtBw, [](float v) { return std::sqrt(v); }); }
Tensor Square(Tensor x) { return UnaryForward(x, &SquareBw, [](float v) { return v * v; }); }
Tensor Abs(Tensor x) { return UnaryForward(x, &AbsBw, [](float v) { return std::abs(v); }); }
Tensor Relu(Tensor x) { return UnaryForward(x, &ReluBw, [](float v) { return v > 0.f ? v : 0.f; }); }
Tensor LeakyRelu(Tensor x, float slope) {
  Tensor y = UnaryForward(x, &LeakyReluBw, [slope](float v) { return v > 0.f ? v : slope * v; });
  y.graph()->node(y).fparam[0] = slope;
  return y;
}
Tensor Tanh(Tensor x) {
  return UnaryForwardKernel(x, &TanhBw, kernels::Active().tanh);
}
Tensor Sigmoid(Tensor x) {
  return UnaryForwardKernel(x, &SigmoidBw, kernels::Active().logistic);
}
Tensor Atan(Tensor x) { return UnaryForward(x, &AtanBw, [](float v) { return std::atan(v); }); }
Tensor Softplus(Tensor x) { return UnaryForward(x, &SoftplusBw, [](float v) { return StableSoftplus(v); }); }
Tensor LogSigmoid(Tensor x) {
  return UnaryForward(x, &LogSigmoidBw, [](float v) { return -StableSoftplus(-v); });
}

Tensor Reshape(Tensor x, const Shape& shape) {
  SSC_CHECK_MSG(shape.size() == x.size(),
                "reshape " + x.shape().ToString() + " -> " + shape.ToString() + " changes the size");
  return G(x).NewView(x, shape, 0);
}

Tensor StopGradient(Tensor x) {
  Graph& g = G(x);
  Tensor y = g.NewView(x, x.shape(), 0);
  g.node(y).requires_grad = false;
  return y;
}

Tensor Concat(std::initializer_list<Tensor> xs, int axis) {
  return Concat(std::span<const Tensor>(xs.begin(), xs.size()), axis);
}

Tensor Concat(std::span<const Tensor> xs, int axis) {
  SSC_CHECK_MSG(!xs.empty(), "concat of no tensors");
  SSC_CHECK_MSG(axis == 0 || axis == -1, "concat supports axis 0 and -1, got " + std::to_string(axis));
  Graph& g = G(xs[0]);
  const Shape s0 = xs[0].shape();
  const int ax = axis == 0 ? 0 : s0.rank() - 1;
  int64_t total = 0;
  bool any = false;
  for (const Tensor& t : xs) {
    SSC_CHECK_MSG(t.graph() == &g, "concat inputs belong to different graphs");
    const Shape& s = t.shape();
    SSC_CHECK_MSG(s.rank() == s0.rank(), "concat of ranks " + s0.ToString() + " and " + s.ToString());
    for (int d = 0; d < s.rank(); ++d)
      SSC_CHECK_MSG(d == ax || s.dim(d) == s0.dim(d),
                    "concat shapes " + s0.ToString() + " and " + s.ToString() + " differ off the axis");
    total += s.dim(ax);
    any = any || t.requires_grad();
  }
  Tensor y = g.NewNode(s0.WithDim(ax, total), {}, nullptr);
  Node& n = g.node(y);
  n.requires_grad = g.grad_enabled() && any;
  n.backward = n.requires_grad ? &ConcatBw : nullptr;
  n.iparam[0] = static_cast<int64_t>(xs.size());
  n.iparam[1] = axis == 0 ? 0 : -1;
  n.extra_inputs = g.arena().AllocInts(static_cast<int64_t>(xs.size()));
  for (size_t k = 0; k < xs.size(); ++k) n.extra_inputs[k] = xs[k].id();
  float* o = n.value;
  if (axis == 0) {
    for (const Tensor& t : xs) {
      std::memcpy(o, t.data(), static_cast<size_t>(t.size()) * sizeof(float));
      o += t.size();
    }
    return y;
  }
  const int64_t rows = s0.rows(), cols = total;
  int64_t col0 = 0;
  for (const Tensor& t : xs) {
    const int64_t w = t.shape().last();
    const float* a = t.data();
    for (int64_t r = 0; r < rows; ++r) std::memcpy(o + r * cols + col0, a + r * w, static_cast<size_t>(w) * sizeof(float));
    col0 += w;
  }
  return y;
}

Tensor Slice(Tensor x, int axis, int64_t start, int64_t len) {
  Graph& g = G(x);
  SSC_CHECK_MSG(axis == 0 || axis == -1, "slice supports axis 0 and -1, got " + std::to_string(axis));
  const Shape s = x.shape();
  const int ax = axis == 0 ? 0 : s.rank() - 1;
  SSC_CHECK_MSG(start >= 0 && len >= 0 && start + len <= s.dim(ax),
                "slice [" + std::to_string(start) + "," + std::to_string(start + len) + ") out of " + s.ToString());
  const Shape out = s.WithDim(ax, len);
  if (ax == 0) return g.NewView(x, out, start * (s.size() / std::max<int64_t>(s.dim(0), 1)));
  Tensor y = g.NewNode(out, {x}, &SliceLastBw);
  g.node(y).iparam[0] = start;
  const int64_t rows = s.rows(), cols = s.last();
  const float* a = x.data();
  float* o = y.data();
  for (int64_t r = 0; r < rows; ++r) std::memcpy(o + r * len, a + r * cols + start, static_cast<size_t>(len) * sizeof(float));
  return y;
}

Tensor Sum(Tensor x) { return Reduce(x, false); }
Tensor Mean(Tensor x) { return Reduce(x, true); }
Tensor SumLast(Tensor x) { return ReduceLast(x, false); }
Tensor MeanLast(Tensor x) { return ReduceLast(x, true); }

Tensor LogSoftmax(Tensor logits) {
  Graph& g = G(logits);
  Tensor y = g.NewNode(logits.shape(), {logits}, &LogSoftmaxBw);
  const int64_t rows = logits.shape().rows(), cols = logits.shape().last();
  for (int64_t r = 0; r < rows; ++r) LogSoftmaxRow(logits.data() + r * cols, cols, y.data() + r * cols);
  return y;
}

Tensor Softmax(Tensor logits) {
  Graph& g = G(logits);
  Tensor y = g.NewNode(logits.shape(), {logits}, &SoftmaxBw);
  const int64_t rows = logits.shape().rows(), cols = logits.shape().last();
  float* o = y.data();
  for (int64_t r = 0; r < rows; ++r) LogSoftmaxRow(logits.data() + r * cols, cols, o + r * cols);
  for (int64_t i = 0; i < rows * cols; ++i) o[i] = std::exp(o[i]);
  return y;
}

Tensor CategoricalEntropy(Tensor logits) {
  Graph& g = G(logits);
  const Shape s = logits.shape();
  const int64_t rows = s.rows(), cols = s.last();
  Tensor y = g.NewNode(RowReduced(s), {logits}, &EntropyBw);
  float* lp = g.arena().AllocFloats(rows * cols);
  g.node(y).aux = lp;
  float* o = y.data();
  for (int64_t r = 0; r < rows; ++r) {
    LogSoftmaxRow(logits.data() + r * cols, cols, lp + r * cols);
    float h = 0.f;
    for (int64_t c = 0; c < cols; ++c) h -= std::exp(lp[r * cols + c]) * lp[r * cols + c];
    o[r] = h;
  }
  return y;
}

Tensor LogProbOf(Tensor logits, std::span<const int32_t> actions) {
  Graph& g = G(logits);
  const Shape s = logits.shape();
  const int64_t rows = s.rows(), cols = s.last();
  int32_t* idx = CopyIndices(g, actions, rows, cols, "LogProbOf");
  Tensor y = g.NewNode(RowReduced(s), {logits}, &LogProbOfBw);
  float* lp = g.arena().AllocFloats(rows * cols);
  Node& n = g.node(y);
  n.aux = lp;
  n.iaux = idx;
  for (int64_t r = 0; r < rows; ++r) {
    LogSoftmaxRow(logits.data() + r * cols, cols, lp + r * cols);
    y.data()[r] = lp[r * cols + idx[r]];
  }
  return y;
}

Tensor Gather(Tensor x, std::span<const int32_t> index) {
  Graph& g = G(x);
  const Shape s = x.shape();
  const int64_t rows = s.rows(), cols = s.last();
  int32_t* idx = CopyIndices(g, index, rows, cols, "Gather");
  Tensor y = g.NewNode(RowReduced(s), {x}, &GatherBw);
  g.node(y).iaux = idx;
  for (int64_t r = 0; r < rows; ++r) y.data()[r] = x.data()[r * cols + idx[r]];
  return y;
}

Tensor SquaredError(Tensor pred, Tensor target) { return Square(Sub(pred, target)); }

Tensor SigmoidCrossEntropyWithLogits(Tensor logits, Tensor labels) {
  Graph& g = G(logits);
  SameGraph(logits, labels);
  SSC_CHECK_MSG(logits.shape() == labels.shape(), "sigmoid cross-entropy: logits " + logits.shape().ToString() +
                                                      " vs labels " + labels.shape().ToString());
  Tensor y = g.NewNode(logits.shape(), {logits, labels}, &SigmoidXentBw);
  const float* z = logits.data();
  const float* t = labels.data();
  float* o = y.data();
  for (int64_t i = 0; i < logits.size(); ++i)
    o[i] = std::max(z[i], 0.f) - z[i] * t[i] + std::log1p(std::exp(-std::abs(z[i])));
  return y;
}

LstmState LstmCell(Tensor x, LstmState state, Tensor w, Tensor b) {
  SSC_CHECK_EQ(x.shape().rank(), 2);
  const int64_t batch = x.dim(0), hidden = state.h.shape().last();
  SSC_CHECK_MSG(state.h.shape() == (Shape{batch, hidden}) && state.c.shape() == (Shape{batch, hidden}),
                "LSTM state " + state.h.shape().ToString() + "/" + state.c.shape().ToString() + " for input " +
                    x.shape().ToString());
  SSC_CHECK_MSG(w.shape() == (Shape{x.dim(1) + hidden, 4 * hidden}),
                "LSTM weight " + w.shape().ToString() + " for input " + x.shape().ToString() + " hidden " +
                    std::to_string(hidden));
  const Tensor gates = Linear(Concat({x, state.h}, -1), w, b);
  const Tensor i = Sigmoid(Slice(gates, -1, 0, hidden));
  const Tensor f = Sigmoid(Slice(gates, -1, hidden, hidden));
  const Tensor gg = Tanh(Slice(gates, -1, 2 * hidden, hidden));
  const Tensor o = Sigmoid(Slice(gates, -1, 3 * hidden, hidden));
  const Tensor c = Add(Mul(f, state.c), Mul(i, gg));
  return {Mul(o, Tanh(c)), c};
}

}  // namespace ssc::nn
