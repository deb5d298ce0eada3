// Double-precision gradient check of every public op of common/nn (ops.h).
//
// For each op the test holds its own double-precision reference forward, written from the
// op's mathematical definition with plain loops (not from the library's code). The output y
// is reduced to a scalar with fixed random weights, L = sum_i w_i y_i. Then:
// - forward: the library's float32 y is compared with the double reference y;
// - gradient: the library's analytic float32 dL/dx from Graph::Backward() is compared with
//   central differences of the DOUBLE reference (step h = 1e-6), per element, with
//   |analytic - numeric| <= abs + rel * |numeric| (1e-5 and 1e-4: measured float32 errors stay
//   below 3% of that on every op; per op if needed).
// Inputs are drawn as float32 values, so both sides see exactly the same numbers. Kinks
// (relu, abs, leaky relu, clip, min/max, max-pool) are kept >= 0.02 away from every input,
// so neither the perturbation (1e-6) nor float rounding crosses one. A check whose numeric
// gradient is ~0 everywhere would be vacuous, so each checked input must have a numeric
// gradient of magnitude > 1e-3 somewhere.
//
// SSC_GRADCHECK_VERBOSE=1 prints, per op, the worst error as a fraction of its tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

using Vec = std::vector<double>;

constexpr double kStep = 1e-6;       // central-difference step on the double reference
constexpr uint64_t kSeed = 20200426;  // fixed: the check is deterministic
constexpr int kMaxReports = 5;        // failures printed per case and kind

enum class Domain {
  kAny,           // U(-1, 1)
  kWide,          // U(-3, 3): saturating ops (tanh, sigmoid, softmax...)
  kPositive,      // U(0.5, 1.5): log, sqrt, divisors
  kAwayFromZero,  // +-U(0.2, 1): abs, relu, reciprocal (kink / pole at 0)
  kSmall,         // U(-0.1, 0.1): min/max partner of kAwayFromZero (gap >= 0.1)
  kDistinct,      // a shuffled grid -1, -0.95, ... (0.05 apart): max-pool, clip
  kProbability,   // U(0.05, 0.95): labels
};

std::vector<float> MakeValues(int64_t n, Domain d, Rng& rng) {
  std::vector<float> v(static_cast<size_t>(n));
  switch (d) {
    case Domain::kAny:
      for (float& x : v) x = static_cast<float>(rng.Uniform(-1, 1));
      break;
    case Domain::kWide:
      for (float& x : v) x = static_cast<float>(rng.Uniform(-3, 3));
      break;
    case Domain::kPositive:
      for (float& x : v) x = static_cast<float>(rng.Uniform(0.5, 1.5));
      break;
    case Domain::kAwayFromZero:
      for (float& x : v) x = static_cast<float>((rng.Uniform() < 0.5 ? -1.0 : 1.0) * rng.Uniform(0.2, 1.0));
      break;
    case Domain::kSmall:
      for (float& x : v) x = static_cast<float>(rng.Uniform(-0.1, 0.1));
      break;
    case Domain::kDistinct:
      for (size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>(-1.0 + 0.05 * static_cast<double>(i));
      for (size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng.UniformInt(i)]);
      break;
    case Domain::kProbability:
      for (float& x : v) x = static_cast<float>(rng.Uniform(0.05, 0.95));
      break;
  }
  return v;
}

// What a reference forward sees: the (perturbed) inputs, and the unperturbed ones for values
// the op treats as constants (StopGradient).
struct RefArgs {
  const std::vector<Vec>& x;
  const std::vector<Vec>& base;
};
using RefFn = std::function<Vec(const RefArgs&)>;
using LibFn = std::function<Tensor(std::vector<Tensor>&)>;

struct Tolerance {
  double fwd_abs = 1e-5;   // float forward vs double reference
  double fwd_rel = 1e-5;
  double grad_abs = 1e-5;  // float analytic gradient vs double central differences
  double grad_rel = 1e-4;
};

struct Case {
  std::string name;
  std::vector<Shape> inputs;
  std::vector<Domain> domains;  // one per input; missing: kAny
  Shape out;                    // expected output shape of the library op
  LibFn lib;
  RefFn ref;
  Tolerance tol{};  // every input's gradient is checked

  Case& Tol(Tolerance t) {
    tol = t;
    return *this;
  }
};

double Dot(const Vec& w, const Vec& y) {
  double s = 0.0;
  for (size_t i = 0; i < w.size(); ++i) s += w[i] * y[i];
  return s;
}

// Tracks the worst error of one kind relative to its tolerance and reports the first few.
struct ErrorTally {
  const char* kind;
  double worst_ratio = 0.0;
  int failures = 0;
  void Add(double got, double want, double tol, const std::string& where) {
    const double err = std::abs(got - want);
    const double ratio = std::isfinite(err) ? err / tol : INFINITY;
    worst_ratio = std::max(worst_ratio, ratio);
    if (ratio <= 1.0) return;
    if (++failures <= kMaxReports)
      ADD_FAILURE() << kind << " mismatch at " << where << ": library " << got << ", double reference " << want
                    << ", |diff| " << err << " > tol " << tol;
  }
};

void RunCase(const Case& c, uint64_t seed) {
  SCOPED_TRACE(c.name);
  ASSERT_TRUE(c.lib && c.ref) << "case without library op or reference";
  Rng rng(seed);
  std::vector<std::vector<float>> xf;
  std::vector<Vec> x;
  for (size_t k = 0; k < c.inputs.size(); ++k) {
    const Domain d = k < c.domains.size() ? c.domains[k] : Domain::kAny;
    xf.push_back(MakeValues(c.inputs[k].size(), d, rng));
    x.emplace_back(xf.back().begin(), xf.back().end());
  }
  const std::vector<Vec> base = x;

  Graph g;
  std::vector<Tensor> ts;
  for (size_t k = 0; k < c.inputs.size(); ++k) ts.push_back(g.Variable(c.inputs[k], xf[k]));
  Tensor y = c.lib(ts);
  const Shape y_shape = y.shape();
  ASSERT_EQ(y_shape, c.out) << "output shape";
  const Vec y_ref = c.ref({x, base});
  ASSERT_EQ(static_cast<int64_t>(y_ref.size()), y_shape.size()) << "reference output size";

  ErrorTally fwd{"forward"};
  for (int64_t i = 0; i < y_shape.size(); ++i) {
    const double want = y_ref[static_cast<size_t>(i)];
    fwd.Add(y.data()[i], want, c.tol.fwd_abs + c.tol.fwd_rel * std::abs(want), "output " + std::to_string(i));
  }

  std::vector<float> wf(static_cast<size_t>(y_shape.size()));
  for (float& v : wf) v = static_cast<float>(rng.Uniform(-1, 1));
  const Vec w(wf.begin(), wf.end());
  g.Backward(Sum(Mul(y, g.Constant(y_shape, wf))));

  ErrorTally grad{"gradient"};
  for (size_t k = 0; k < x.size(); ++k) {
    ASSERT_NE(ts[k].grad(), nullptr) << "input " << k << " got no gradient";
    double max_numeric = 0.0;
    for (size_t i = 0; i < x[k].size(); ++i) {
      const double saved = x[k][i];
      x[k][i] = saved + kStep;
      const double lp = Dot(w, c.ref({x, base}));
      x[k][i] = saved - kStep;
      const double lm = Dot(w, c.ref({x, base}));
      x[k][i] = saved;
      const double numeric = (lp - lm) / (2.0 * kStep);
      max_numeric = std::max(max_numeric, std::abs(numeric));
      grad.Add(ts[k].grad()[i], numeric, c.tol.grad_abs + c.tol.grad_rel * std::abs(numeric),
               "input " + std::to_string(k) + " element " + std::to_string(i));
    }
    EXPECT_GT(max_numeric, 1e-3) << "input " << k << ": the reference gradient is ~0, the check would be vacuous";
  }
  EXPECT_EQ(fwd.failures, 0) << "forward mismatches";
  EXPECT_EQ(grad.failures, 0) << "gradient mismatches";
  if (std::getenv("SSC_GRADCHECK_VERBOSE") != nullptr)
    std::printf("%-28s worst forward err/tol %.3g, gradient err/tol %.3g\n", c.name.c_str(), fwd.worst_ratio,
                grad.worst_ratio);
}

// --- Reference building blocks (double, from the definitions) ---

Shape S(std::initializer_list<int64_t> d) { return Shape(d); }

// Element (r, c) of an operand seen as [rows, last] under the broadcasting of ops.h: a
// single row repeats over rows, a single column over columns (a scalar is both).
double Bcast(const Vec& v, const Shape& s, int64_t r, int64_t c) {
  const int64_t rr = s.rows() == 1 ? 0 : r, cc = s.last() == 1 ? 0 : c;
  return v[static_cast<size_t>(rr * s.last() + cc)];
}

double Sigm(double z) { return 1.0 / (1.0 + std::exp(-z)); }

Case Unary(std::string name, Shape shape, Domain d, LibFn lib, std::function<double(double)> f) {
  RefFn ref = [f](const RefArgs& a) {
    Vec y(a.x[0].size());
    for (size_t i = 0; i < y.size(); ++i) y[i] = f(a.x[0][i]);
    return y;
  };
  return Case{std::move(name), {shape}, {d}, shape, std::move(lib), std::move(ref)};
}

Case Binary(std::string name, Shape a, Shape b, std::vector<Domain> d, LibFn lib,
            std::function<double(double, double)> f) {
  const Shape out = a.size() >= b.size() ? a : b;
  RefFn ref = [=](const RefArgs& in) {
    Vec y(static_cast<size_t>(out.size()));
    for (int64_t r = 0; r < out.rows(); ++r)
      for (int64_t c = 0; c < out.last(); ++c)
        y[static_cast<size_t>(r * out.last() + c)] = f(Bcast(in.x[0], a, r, c), Bcast(in.x[1], b, r, c));
    return y;
  };
  return Case{std::move(name), {a, b}, std::move(d), out, std::move(lib), std::move(ref)};
}

// Applies `f` to every row of a [rows, d] matrix; f returns the output row.
Vec PerRow(const Vec& x, int64_t d, const std::function<Vec(const double*)>& f) {
  Vec y;
  for (size_t r = 0; r * static_cast<size_t>(d) < x.size(); ++r) {
    const Vec row = f(x.data() + r * static_cast<size_t>(d));
    y.insert(y.end(), row.begin(), row.end());
  }
  return y;
}

// log sum_j exp(x_j), directly (inputs here are bounded, double does not overflow).
double LogSumExp(const double* x, int64_t d) {
  double s = 0.0;
  for (int64_t j = 0; j < d; ++j) s += std::exp(x[j]);
  return std::log(s);
}

// y [n, m] = a [n, k] b [k, m] (+ bias[m] if given).
Vec MatMulRef(const Vec& a, const Vec& b, int64_t n, int64_t k, int64_t m, const Vec* bias) {
  Vec y(static_cast<size_t>(n * m), 0.0);
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = 0; j < m; ++j) {
      double s = bias ? (*bias)[static_cast<size_t>(j)] : 0.0;
      for (int64_t l = 0; l < k; ++l) s += a[static_cast<size_t>(i * k + l)] * b[static_cast<size_t>(l * m + j)];
      y[static_cast<size_t>(i * m + j)] = s;
    }
  return y;
}

// 3x3 convolution, stride 1, zero padding 1, NHWC; w[(ky*3+kx)*C + c][o]. relu: on the input.
Vec ConvRef(const Vec& x, const Vec& w, const Vec& b, const Shape& xs, int64_t cout, bool relu) {
  const int64_t n = xs[0], h = xs[1], wd = xs[2], c = xs[3];
  Vec y(static_cast<size_t>(n * h * wd * cout));
  for (int64_t in = 0; in < n; ++in)
    for (int64_t yy = 0; yy < h; ++yy)
      for (int64_t xx = 0; xx < wd; ++xx)
        for (int64_t o = 0; o < cout; ++o) {
          double s = b[static_cast<size_t>(o)];
          for (int64_t ky = 0; ky < 3; ++ky)
            for (int64_t kx = 0; kx < 3; ++kx) {
              const int64_t sy = yy + ky - 1, sx = xx + kx - 1;
              if (sy < 0 || sy >= h || sx < 0 || sx >= wd) continue;
              for (int64_t ci = 0; ci < c; ++ci) {
                double v = x[static_cast<size_t>(((in * h + sy) * wd + sx) * c + ci)];
                if (relu) v = std::max(v, 0.0);
                s += v * w[static_cast<size_t>(((ky * 3 + kx) * c + ci) * cout + o)];
              }
            }
          y[static_cast<size_t>(((in * h + yy) * wd + xx) * cout + o)] = s;
        }
  return y;
}

Case Conv(std::string name, Shape xs, int64_t cout, bool relu) {
  const Shape ws = S({9 * xs[3], cout}), bs = S({cout});
  LibFn lib = relu ? LibFn([](std::vector<Tensor>& t) { return ReluConv2d3x3(t[0], t[1], t[2]); })
                   : LibFn([](std::vector<Tensor>& t) { return Conv2d3x3(t[0], t[1], t[2]); });
  RefFn ref = [=](const RefArgs& a) { return ConvRef(a.x[0], a.x[1], a.x[2], xs, cout, relu); };
  // Sums of up to 9*C products: float rounding of the forward grows with C.
  return Case{std::move(name),
              {xs, ws, bs},
              {relu ? Domain::kAwayFromZero : Domain::kAny},
              xs.WithDim(3, cout),
              std::move(lib),
              std::move(ref)}
      .Tol({/*fwd_abs=*/1e-5 * static_cast<double>(xs[3]), /*fwd_rel=*/1e-5, /*grad_abs=*/1e-5, /*grad_rel=*/1e-4});
}

Case MaxPool(std::string name, Shape xs) {
  const int64_t n = xs[0], h = xs[1], wd = xs[2], c = xs[3];
  const int64_t oh = (h - 1) / 2 + 1, ow = (wd - 1) / 2 + 1;
  RefFn ref = [=](const RefArgs& a) {
    Vec y;
    for (int64_t in = 0; in < n; ++in)
      for (int64_t oy = 0; oy < oh; ++oy)
        for (int64_t ox = 0; ox < ow; ++ox)
          for (int64_t ci = 0; ci < c; ++ci) {
            double m = -INFINITY;  // padding never wins
            for (int64_t ky = 0; ky < 3; ++ky)
              for (int64_t kx = 0; kx < 3; ++kx) {
                const int64_t sy = 2 * oy + ky - 1, sx = 2 * ox + kx - 1;
                if (sy < 0 || sy >= h || sx < 0 || sx >= wd) continue;
                m = std::max(m, a.x[0][static_cast<size_t>(((in * h + sy) * wd + sx) * c + ci)]);
              }
            y.push_back(m);
          }
    return y;
  };
  return Case{std::move(name), {xs}, {Domain::kDistinct}, S({n, oh, ow, c}),
              [](std::vector<Tensor>& t) { return MaxPool3x3s2(t[0]); }, std::move(ref)};
}

// One LSTM step from the definition, output per row [h' (H), c' (H)].
Vec LstmRef(const RefArgs& a, int64_t bsz, int64_t in, int64_t hid) {
  const Vec &x = a.x[0], &h = a.x[1], &c = a.x[2], &w = a.x[3], &b = a.x[4];
  Vec y;
  for (int64_t r = 0; r < bsz; ++r) {
    Vec z(static_cast<size_t>(4 * hid));
    for (int64_t j = 0; j < 4 * hid; ++j) {
      double s = b[static_cast<size_t>(j)];
      for (int64_t l = 0; l < in; ++l) s += x[static_cast<size_t>(r * in + l)] * w[static_cast<size_t>(l * 4 * hid + j)];
      for (int64_t l = 0; l < hid; ++l)
        s += h[static_cast<size_t>(r * hid + l)] * w[static_cast<size_t>((in + l) * 4 * hid + j)];
      z[static_cast<size_t>(j)] = s;
    }
    Vec hn(static_cast<size_t>(hid)), cn(static_cast<size_t>(hid));
    for (int64_t j = 0; j < hid; ++j) {
      const double ig = Sigm(z[static_cast<size_t>(j)]), fg = Sigm(z[static_cast<size_t>(hid + j)]);
      const double gg = std::tanh(z[static_cast<size_t>(2 * hid + j)]), og = Sigm(z[static_cast<size_t>(3 * hid + j)]);
      cn[static_cast<size_t>(j)] = fg * c[static_cast<size_t>(r * hid + j)] + ig * gg;
      hn[static_cast<size_t>(j)] = og * std::tanh(cn[static_cast<size_t>(j)]);
    }
    y.insert(y.end(), hn.begin(), hn.end());
    y.insert(y.end(), cn.begin(), cn.end());
  }
  return y;
}

// --- The cases: every public op of ops.h ---

using T = std::vector<Tensor>&;
constexpr Domain A = Domain::kAny, W = Domain::kWide, P = Domain::kPositive, Z = Domain::kAwayFromZero,
                 Sm = Domain::kSmall, D = Domain::kDistinct;

void AddLinearAlgebra(std::vector<Case>& cs) {
  cs.push_back({"matmul", {S({3, 4}), S({4, 5})}, {}, S({3, 5}), [](T t) { return MatMul(t[0], t[1]); },
                [](const RefArgs& a) { return MatMulRef(a.x[0], a.x[1], 3, 4, 5, nullptr); }});
  cs.push_back({"linear_rank3", {S({2, 3, 4}), S({4, 5}), S({5})}, {}, S({2, 3, 5}),
                [](T t) { return Linear(t[0], t[1], t[2]); },
                [](const RefArgs& a) { return MatMulRef(a.x[0], a.x[1], 6, 4, 5, &a.x[2]); }});
  cs.push_back({"linear_nobias", {S({3, 4}), S({4, 2})}, {}, S({3, 2}), [](T t) { return Linear(t[0], t[1]); },
                [](const RefArgs& a) { return MatMulRef(a.x[0], a.x[1], 3, 4, 2, nullptr); }});
}

void AddBroadcasting(std::vector<Case>& cs) {
  struct Op {
    std::string name;
    Tensor (*lib)(Tensor, Tensor);
    double (*f)(double, double);
    Domain da, db;
  };
  const std::vector<Op> ops = {
      {"add", &Add, [](double p, double q) { return p + q; }, A, A},
      {"sub", &Sub, [](double p, double q) { return p - q; }, A, A},
      {"mul", &Mul, [](double p, double q) { return p * q; }, A, A},
      {"div", &Div, [](double p, double q) { return p / q; }, A, P},
      // |a| >= 0.2 and |b| <= 0.1: the comparison is never within 0.1 of a tie.
      {"minimum", &Minimum, [](double p, double q) { return std::min(p, q); }, Z, Sm},
      {"maximum", &Maximum, [](double p, double q) { return std::max(p, q); }, Z, Sm},
  };
  const std::vector<std::pair<std::string, Shape>> forms = {
      {"same", S({3, 4})}, {"row", S({4})}, {"row2", S({1, 4})}, {"col", S({3, 1})}, {"scalar", S({1})}};
  for (const Op& op : ops) {
    auto* lib = op.lib;
    LibFn fn = [lib](T t) { return lib(t[0], t[1]); };
    for (const auto& [form, small] : forms) {
      cs.push_back(Binary(op.name + "_" + form, S({3, 4}), small, {op.da, op.db}, fn, op.f));
      // Broadcast operand on the left. min/max: it takes the small values, so which side
      // wins varies over the full operand's signs (a lone scalar with |a| >= 0.2 would win
      // everywhere or nowhere, and one input's gradient would be all zero).
      const bool minmax = op.da == Z;
      if (form != "same")
        cs.push_back(Binary(op.name + "_left_" + form, small, S({3, 4}), {minmax ? op.db : op.da, minmax ? op.da : op.db},
                            fn, op.f));
    }
    // Higher rank: a row over [2,3,4] and a column over NHWC.
    cs.push_back(Binary(op.name + "_rank3_row", S({2, 3, 4}), S({4}), {op.da, op.db}, fn, op.f));
    cs.push_back(Binary(op.name + "_rank4_col", S({2, 2, 2, 3}), S({2, 2, 2, 1}), {op.da, op.db}, fn, op.f));
  }
}

void AddScalarAndShape(std::vector<Case>& cs) {
  const double s = static_cast<double>(-2.5f), add = static_cast<double>(0.7f);
  const double lo = static_cast<double>(-0.33f), hi = static_cast<double>(0.27f);
  cs.push_back(Unary("scale", S({3, 4}), A, [](T t) { return Scale(t[0], -2.5f); }, [s](double v) { return s * v; }));
  cs.push_back(Unary("add_scalar_op", S({3, 4}), A, [](T t) { return AddScalar(t[0], 0.7f); },
                     [add](double v) { return v + add; }));
  cs.push_back(Unary("neg", S({3, 4}), A, [](T t) { return Neg(t[0]); }, [](double v) { return -v; }));
  cs.push_back(Unary("reciprocal", S({3, 4}), Z, [](T t) { return Reciprocal(t[0]); },
                     [](double v) { return 1.0 / v; }));
  // Values -1, -0.95, ..., 0.95: the bounds are >= 0.02 from every value, some in, some out.
  cs.push_back(Unary("clip", S({4, 10}), D, [](T t) { return Clip(t[0], -0.33f, 0.27f); },
                     [lo, hi](double v) { return std::min(std::max(v, lo), hi); }));

  const RefFn identity = [](const RefArgs& a) { return a.x[0]; };
  cs.push_back({"reshape", {S({2, 6})}, {}, S({3, 4}), [](T t) { return Reshape(t[0], S({3, 4})); }, identity});
  cs.push_back({"reshape_rank4", {S({4, 6})}, {}, S({2, 2, 3, 2}),
                [](T t) { return Reshape(t[0], S({2, 2, 3, 2})); }, identity});
  // A view feeding an op (the gradient lands in the view's root buffer).
  cs.push_back({"reshape_then_op", {S({2, 6})}, {}, S({3, 4}), [](T t) { return Square(Reshape(t[0], S({3, 4}))); },
                [](const RefArgs& a) {
                  Vec y = a.x[0];
                  for (double& v : y) v *= v;
                  return y;
                }});

  const RefFn append = [](const RefArgs& a) {
    Vec y;
    for (const Vec& v : a.x) y.insert(y.end(), v.begin(), v.end());
    return y;
  };
  cs.push_back({"concat0", {S({2, 3}), S({1, 3}), S({3, 3})}, {}, S({6, 3}),
                [](T t) { return Concat({t[0], t[1], t[2]}, 0); }, append});
  cs.push_back({"concat0_rank3", {S({1, 2, 2}), S({2, 2, 2})}, {}, S({3, 2, 2}),
                [](T t) { return Concat({t[0], t[1]}, 0); }, append});
  // Last axis: row r of the result is row r of every input in order.
  auto concat_last = [](std::vector<int64_t> widths, int64_t rows) {
    return RefFn([widths, rows](const RefArgs& a) {
      Vec y;
      for (int64_t r = 0; r < rows; ++r)
        for (size_t k = 0; k < widths.size(); ++k)
          for (int64_t j = 0; j < widths[k]; ++j) y.push_back(a.x[k][static_cast<size_t>(r * widths[k] + j)]);
      return y;
    });
  };
  cs.push_back({"concat_last", {S({2, 3}), S({2, 1}), S({2, 4})}, {}, S({2, 8}),
                [](T t) { return Concat({t[0], t[1], t[2]}, -1); }, concat_last({3, 1, 4}, 2)});
  cs.push_back({"concat_last_rank3", {S({2, 2, 3}), S({2, 2, 2})}, {}, S({2, 2, 5}),
                [](T t) {
                  const Tensor xs[2] = {t[0], t[1]};
                  return Concat(std::span<const Tensor>(xs), -1);
                },
                concat_last({3, 2}, 4)});

  cs.push_back({"slice0", {S({4, 3})}, {}, S({2, 3}), [](T t) { return Slice(t[0], 0, 1, 2); },
                [](const RefArgs& a) { return Vec(a.x[0].begin() + 3, a.x[0].begin() + 9); }});
  cs.push_back({"slice0_rank3", {S({3, 2, 2})}, {}, S({2, 2, 2}), [](T t) { return Square(Slice(t[0], 0, 1, 2)); },
                [](const RefArgs& a) {
                  Vec y(a.x[0].begin() + 4, a.x[0].end());
                  for (double& v : y) v *= v;
                  return y;
                }});
  cs.push_back({"slice_last", {S({2, 5})}, {}, S({2, 3}), [](T t) { return Slice(t[0], -1, 1, 3); },
                [](const RefArgs& a) {
                  Vec y;
                  for (int64_t r = 0; r < 2; ++r)
                    for (int64_t j = 1; j < 4; ++j) y.push_back(a.x[0][static_cast<size_t>(r * 5 + j)]);
                  return y;
                }});

  // y = sg(x) * x + sg(x)^2: the stopped value is a constant, so dy/dx = x (not 4x).
  cs.push_back({"stop_gradient", {S({3, 4})}, {}, S({3, 4}),
                [](T t) { return Add(Mul(StopGradient(t[0]), t[0]), Square(StopGradient(t[0]))); },
                [](const RefArgs& a) {
                  Vec y(a.x[0].size());
                  for (size_t i = 0; i < y.size(); ++i) y[i] = a.base[0][i] * a.x[0][i] + a.base[0][i] * a.base[0][i];
                  return y;
                }});
}

void AddReductions(std::vector<Case>& cs) {
  auto total = [](const Vec& v) {
    double s = 0.0;
    for (double e : v) s += e;
    return s;
  };
  cs.push_back({"sum", {S({3, 4})}, {}, S({1}), [](T t) { return Sum(t[0]); },
                [total](const RefArgs& a) { return Vec{total(a.x[0])}; }});
  cs.push_back({"mean", {S({2, 3, 4})}, {}, S({1}), [](T t) { return Mean(t[0]); },
                [total](const RefArgs& a) { return Vec{total(a.x[0]) / 24.0}; }});
  auto row_reduce = [](int64_t d, bool mean) {
    return RefFn([d, mean](const RefArgs& a) {
      return PerRow(a.x[0], d, [d, mean](const double* r) {
        double s = 0.0;
        for (int64_t j = 0; j < d; ++j) s += r[j];
        return Vec{mean ? s / static_cast<double>(d) : s};
      });
    });
  };
  cs.push_back({"sum_last", {S({3, 4})}, {}, S({3, 1}), [](T t) { return SumLast(t[0]); }, row_reduce(4, false)});
  cs.push_back({"mean_last", {S({2, 3, 4})}, {}, S({2, 3, 1}), [](T t) { return MeanLast(t[0]); },
                row_reduce(4, true)});
}

void AddElementwise(std::vector<Case>& cs) {
  const double slope = static_cast<double>(0.1f);
  cs.push_back(Unary("exp", S({3, 4}), A, [](T t) { return Exp(t[0]); }, [](double v) { return std::exp(v); }));
  cs.push_back(Unary("log", S({3, 4}), P, [](T t) { return Log(t[0]); }, [](double v) { return std::log(v); }));
  cs.push_back(Unary("sqrt", S({3, 4}), P, [](T t) { return Sqrt(t[0]); }, [](double v) { return std::sqrt(v); }));
  cs.push_back(Unary("square", S({3, 4}), A, [](T t) { return Square(t[0]); }, [](double v) { return v * v; }));
  cs.push_back(Unary("abs", S({3, 4}), Z, [](T t) { return Abs(t[0]); }, [](double v) { return std::abs(v); }));
  cs.push_back(Unary("relu", S({3, 4}), Z, [](T t) { return Relu(t[0]); }, [](double v) { return v > 0 ? v : 0.0; }));
  cs.push_back(Unary("leaky_relu", S({3, 4}), Z, [](T t) { return LeakyRelu(t[0], 0.1f); },
                     [slope](double v) { return v > 0 ? v : slope * v; }));
  cs.push_back(Unary("tanh", S({3, 4}), W, [](T t) { return Tanh(t[0]); }, [](double v) { return std::tanh(v); }));
  cs.push_back(Unary("sigmoid", S({3, 4}), W, [](T t) { return Sigmoid(t[0]); }, &Sigm));
  cs.push_back(Unary("atan", S({3, 4}), W, [](T t) { return Atan(t[0]); }, [](double v) { return std::atan(v); }));
  // Definitions: softplus = log(1 + e^x), log sigmoid = log(1 / (1 + e^-x)).
  cs.push_back(Unary("softplus", S({3, 4}), W, [](T t) { return Softplus(t[0]); },
                     [](double v) { return std::log(1.0 + std::exp(v)); }));
  cs.push_back(Unary("log_sigmoid", S({3, 4}), W, [](T t) { return LogSigmoid(t[0]); },
                     [](double v) { return std::log(Sigm(v)); }));
}

void AddDistributions(std::vector<Case>& cs) {
  cs.push_back({"log_softmax", {S({3, 5})}, {W}, S({3, 5}), [](T t) { return LogSoftmax(t[0]); },
                [](const RefArgs& a) {
                  return PerRow(a.x[0], 5, [](const double* r) {
                    const double lse = LogSumExp(r, 5);
                    Vec y(5);
                    for (int j = 0; j < 5; ++j) y[static_cast<size_t>(j)] = r[j] - lse;
                    return y;
                  });
                }});
  cs.push_back({"softmax", {S({2, 2, 5})}, {W}, S({2, 2, 5}), [](T t) { return Softmax(t[0]); },
                [](const RefArgs& a) {
                  return PerRow(a.x[0], 5, [](const double* r) {
                    double z = 0.0;
                    for (int j = 0; j < 5; ++j) z += std::exp(r[j]);
                    Vec y(5);
                    for (int j = 0; j < 5; ++j) y[static_cast<size_t>(j)] = std::exp(r[j]) / z;
                    return y;
                  });
                }});
  cs.push_back({"categorical_entropy", {S({4, 5})}, {W}, S({4, 1}), [](T t) { return CategoricalEntropy(t[0]); },
                [](const RefArgs& a) {
                  return PerRow(a.x[0], 5, [](const double* r) {
                    double z = 0.0;
                    for (int j = 0; j < 5; ++j) z += std::exp(r[j]);
                    double h = 0.0;
                    for (int j = 0; j < 5; ++j) {
                      const double p = std::exp(r[j]) / z;
                      h -= p * std::log(p);
                    }
                    return Vec{h};
                  });
                }});
  static constexpr int32_t kActions[4] = {0, 4, 2, 2};
  cs.push_back({"log_prob_of", {S({4, 5})}, {W}, S({4, 1}), [](T t) { return LogProbOf(t[0], kActions); },
                [](const RefArgs& a) {
                  Vec y;
                  for (int n = 0; n < 4; ++n) {
                    const double* r = a.x[0].data() + 5 * n;
                    y.push_back(r[kActions[n]] - LogSumExp(r, 5));
                  }
                  return y;
                }});
  static constexpr int32_t kIndex[3] = {3, 0, 3};
  cs.push_back({"gather", {S({3, 4})}, {}, S({3, 1}), [](T t) { return Gather(t[0], kIndex); },
                [](const RefArgs& a) {
                  Vec y;
                  for (int n = 0; n < 3; ++n) y.push_back(a.x[0][static_cast<size_t>(4 * n + kIndex[n])]);
                  return y;
                }});
  cs.push_back(Binary("squared_error", S({3, 4}), S({3, 4}), {A, A}, [](T t) { return SquaredError(t[0], t[1]); },
                      [](double p, double q) { return (p - q) * (p - q); }));
  // Definition: -(y log sigmoid(z) + (1 - y) log(1 - sigmoid(z))); both inputs get a gradient.
  cs.push_back(Binary("sigmoid_xent", S({3, 4}), S({3, 4}), {W, Domain::kProbability},
                      [](T t) { return SigmoidCrossEntropyWithLogits(t[0], t[1]); },
                      [](double z, double y) { return -(y * std::log(Sigm(z)) + (1.0 - y) * std::log(1.0 - Sigm(z))); }));
}

void AddConvolutional(std::vector<Case>& cs) {
  // Direct (AVX-512) path: Cout in {8, 16, 32, 48, 64}, compile-time C (3, 8, 16) and runtime C.
  cs.push_back(Conv("conv_direct_16_rgb", S({2, 3, 5, 3}), 16, false));
  cs.push_back(Conv("conv_direct_32_rgb", S({1, 3, 5, 3}), 32, false));
  cs.push_back(Conv("conv_direct_16_c16", S({1, 2, 3, 16}), 16, false));
  cs.push_back(Conv("conv_direct_16_c8", S({1, 3, 4, 8}), 16, false));
  cs.push_back(Conv("conv_direct_48_c2", S({1, 2, 2, 2}), 48, false));
  cs.push_back(Conv("conv_direct_64_c1", S({1, 2, 3, 1}), 64, false));
  // Cout 8 (the location net's first section): RGB, 8 and 16 channels in (the last is also
  // an 8 -> 16 conv's input gradient), a run-time channel count.
  cs.push_back(Conv("conv_direct_8_rgb", S({2, 3, 5, 3}), 8, false));
  cs.push_back(Conv("conv_direct_8_c8", S({1, 3, 4, 8}), 8, false));
  cs.push_back(Conv("conv_direct_8_c16", S({1, 2, 3, 16}), 8, false));
  cs.push_back(Conv("conv_direct_8_c5", S({1, 2, 17, 5}), 8, false));
  // im2col fallback: Cout neither 8 nor a multiple of 16.
  cs.push_back(Conv("conv_fallback_5", S({2, 3, 4, 3}), 5, false));
  cs.push_back(Conv("conv_fallback_1x1_image", S({1, 1, 1, 2}), 3, false));
  // Fused ReLU: the direct kernels need Cin and Cout in {8, 16..64}; otherwise Relu + conv.
  cs.push_back(Conv("relu_conv_fused_16", S({1, 2, 3, 16}), 16, true));
  cs.push_back(Conv("relu_conv_fused_8", S({1, 3, 4, 8}), 8, true));
  cs.push_back(Conv("relu_conv_fallback_5", S({1, 3, 4, 3}), 5, true));
  // Distinct values 0.05 apart: the arg-max of every window is unambiguous.
  cs.push_back(MaxPool("maxpool_odd", S({2, 5, 6, 3})));
  cs.push_back(MaxPool("maxpool_even", S({1, 4, 4, 2})));
}

void AddRecurrentAndComposite(std::vector<Case>& cs) {
  cs.push_back({"lstm_cell", {S({3, 4}), S({3, 5}), S({3, 5}), S({9, 20}), S({20})}, {}, S({3, 10}),
                [](T t) {
                  LstmState s = LstmCell(t[0], {t[1], t[2]}, t[3], t[4]);
                  return Concat({s.h, s.c}, -1);
                },
                [](const RefArgs& a) { return LstmRef(a, 3, 4, 5); }});
  // A tensor used several times: y = h*h + h w + x with h = tanh(x w); gradients accumulate.
  cs.push_back({"reuse", {S({3, 4}), S({4, 4})}, {}, S({3, 4}),
                [](T t) {
                  Tensor h = Tanh(MatMul(t[0], t[1]));
                  return Add(Mul(h, h), MatMul(h, t[1])) + t[0];
                },
                [](const RefArgs& a) {
                  Vec h = MatMulRef(a.x[0], a.x[1], 3, 4, 4, nullptr);
                  for (double& v : h) v = std::tanh(v);
                  Vec y = MatMulRef(h, a.x[1], 3, 4, 4, nullptr);
                  for (size_t i = 0; i < y.size(); ++i) y[i] += h[i] * h[i] + a.x[0][i];
                  return y;
                }});
}

std::vector<Case> Cases() {
  std::vector<Case> cs;
  AddLinearAlgebra(cs);
  AddBroadcasting(cs);
  AddScalarAndShape(cs);
  AddReductions(cs);
  AddElementwise(cs);
  AddDistributions(cs);
  AddConvolutional(cs);
  AddRecurrentAndComposite(cs);
  return cs;
}

TEST(GradCheckDouble, EveryOp) {
  const std::vector<Case> cs = Cases();
  std::vector<std::string> names;
  for (const Case& c : cs) names.push_back(c.name);
  std::sort(names.begin(), names.end());
  ASSERT_EQ(std::adjacent_find(names.begin(), names.end()), names.end()) << "two cases share a name";
  for (size_t i = 0; i < cs.size(); ++i) RunCase(cs[i], DeriveSeed(kSeed, i));
}

// Central differences of the double reference are accurate far below the tolerances, so a
// failure above is the library's: on a known function the harness's numeric gradient matches
// the exact derivative to 1e-8.
TEST(GradCheckDouble, CentralDifferencesAreAccurate) {
  for (double v : {-2.0, -0.3, 0.4, 1.7}) {
    const double numeric = (std::tanh(v + kStep) - std::tanh(v - kStep)) / (2.0 * kStep);
    const double exact = 1.0 - std::tanh(v) * std::tanh(v);
    EXPECT_NEAR(numeric, exact, 1e-8) << v;
  }
}

}  // namespace
}  // namespace ssc::nn
