#include "common/models/extra_ops.h"

#include <cmath>
#include <cstring>

#include "common/nn/kernels.h"

namespace ssc::models {
namespace {


void TanBackward(nn::Graph& g, nn::Node& n) {
  nn::Node& x = g.node(n.inputs[0]);
  if (!x.requires_grad) return;
  const int64_t size = n.shape.size();
  for (int64_t i = 0; i < size; ++i) x.grad[i] += n.grad[i] * (1.f + n.value[i] * n.value[i]);
}

// Saved intermediates of LstmSequence, carved from one arena block (n.aux):
//   acts  [T*B, 4H]  gate activations (i, f, g, o after their nonlinearities)
//   tanhc [T*B, H]   tanh(c_t)
//   c     [T*B, H]   c_t
//   hprev [T*B, H]   the masked h fed into step t
//   cprev [T*B, H]   the masked c fed into step t
// iparam: [0] T, [1] B, [2] H.
struct LstmSaved {
  float *acts, *tanhc, *c, *hprev, *cprev;
  static int64_t Floats(int64_t rows, int64_t h) { return rows * (4 * h + 4 * h); }
  LstmSaved(float* base, int64_t rows, int64_t h)
      : acts(base), tanhc(base + rows * 4 * h), c(tanhc + rows * h), hprev(c + rows * h), cprev(hprev + rows * h) {}
};

void LstmSequenceBackward(nn::Graph& g, nn::Node& n) {
  const int64_t steps = n.iparam[0], batch = n.iparam[1], hidden = n.iparam[2], rows = steps * batch;
  nn::Node& gx = g.node(n.inputs[0]);
  nn::Node& wh = g.node(n.inputs[1]);
  nn::Node& h0 = g.node(n.inputs[2]);
  nn::Node& c0 = g.node(n.inputs[3]);
  const LstmSaved s(n.aux, rows, hidden);
  const int32_t* start = n.iaux;  // nullptr: no episode starts
  float* dgates = g.arena().AllocFloats(rows * 4 * hidden);
  float* dh_next = g.arena().AllocFloats(batch * hidden);
  float* dc_next = g.arena().AllocFloats(batch * hidden);
  std::memset(dh_next, 0, static_cast<size_t>(batch * hidden) * sizeof(float));
  std::memcpy(dc_next, n.grad + rows * hidden, static_cast<size_t>(batch * hidden) * sizeof(float));
  const nn::kernels::Table& kt = nn::kernels::Active();
  for (int64_t t = steps - 1; t >= 0; --t) {
    for (int64_t b = 0; b < batch; ++b) {
      const int64_t r = t * batch + b;
      const float* a = s.acts + r * 4 * hidden;
      float* dz = dgates + r * 4 * hidden;
      const float* dout = n.grad + r * hidden;
      float* dhn = dh_next + b * hidden;
      float* dcn = dc_next + b * hidden;
      for (int64_t j = 0; j < hidden; ++j) {
        const float i = a[j], f = a[hidden + j], gg = a[2 * hidden + j], o = a[3 * hidden + j];
        const float tc = s.tanhc[r * hidden + j];
        const float dh = dout[j] + dhn[j];
        const float dc = dh * o * (1.f - tc * tc) + dcn[j];
        dz[j] = dc * gg * i * (1.f - i);
        dz[hidden + j] = dc * s.cprev[r * hidden + j] * f * (1.f - f);
        dz[2 * hidden + j] = dc * i * (1.f - gg * gg);
        dz[3 * hidden + j] = dh * tc * o * (1.f - o);
        dcn[j] = dc * f;  // d c_prev (masked below)
      }
    }
    // d h_prev = dz W_h^T, then the episode-start masks cut the gradient where the state was zeroed.
    kt.gemm(false, true, batch, hidden, 4 * hidden, dgates + t * batch * 4 * hidden, 4 * hidden, wh.value, 4 * hidden,
            /*accumulate=*/false, dh_next, hidden);
    if (start != nullptr)
      for (int64_t b = 0; b < batch; ++b)
        if (start[t * batch + b]) {
          std::memset(dh_next + b * hidden, 0, static_cast<size_t>(hidden) * sizeof(float));
          std::memset(dc_next + b * hidden, 0, static_cast<size_t>(hidden) * sizeof(float));
        }
  }
  if (gx.requires_grad) {
    const int64_t size = rows * 4 * hidden;
    for (int64_t k = 0; k < size; ++k) gx.grad[k] += dgates[k];
  }
  // dW_h [H, 4H] += hprev^T dgates.
  if (wh.requires_grad)
    kt.gemm(true, false, hidden, 4 * hidden, rows, s.hprev, hidden, dgates, 4 * hidden, /*accumulate=*/true, wh.grad,
            4 * hidden);
  if (h0.requires_grad)
    for (int64_t k = 0; k < batch * hidden; ++k) h0.grad[k] += dh_next[k];
  if (c0.requires_grad)
    for (int64_t k = 0; k < batch * hidden; ++k) c0.grad[k] += dc_next[k];
}

}  // namespace

nn::Tensor Tan(nn::Tensor x) {
  SSC_CHECK_MSG(x.valid(), "Tan of an empty tensor");
  nn::Tensor y = x.graph()->NewNode(x.shape(), {x}, &TanBackward);
  const float* a = x.data();
  float* o = y.data();
  const int64_t size = x.size();
  for (int64_t i = 0; i < size; ++i) o[i] = std::tan(a[i]);
  return y;
}

LstmSequenceOutputs LstmSequence(nn::Tensor gates_x, nn::Tensor w_h, nn::Tensor h0, nn::Tensor c0, int64_t steps,
                                 std::span<const uint8_t> episode_start) {
  SSC_CHECK_MSG(gates_x.valid() && w_h.valid() && h0.valid() && c0.valid(), "LstmSequence of an empty tensor");
  nn::Graph& g = *gates_x.graph();
  SSC_CHECK_MSG(h0.shape().rank() == 2, "LstmSequence h0 must be [B,H], got " + h0.shape().ToString());
  const int64_t batch = h0.dim(0), hidden = h0.dim(1), rows = steps * batch;
  SSC_CHECK_GT(steps, 0);
  SSC_CHECK_MSG(c0.shape() == h0.shape(), "LstmSequence c0 " + c0.shape().ToString() + " vs h0 " + h0.shape().ToString());
  SSC_CHECK_MSG(w_h.shape() == (nn::Shape{hidden, 4 * hidden}),
                "LstmSequence w_h must be [H,4H] = [" + std::to_string(hidden) + "," + std::to_string(4 * hidden) +
                    "], got " + w_h.shape().ToString());
  SSC_CHECK_MSG(gates_x.shape() == (nn::Shape{rows, 4 * hidden}),
                "LstmSequence gates_x must be [T*B,4H] = [" + std::to_string(rows) + "," +
                    std::to_string(4 * hidden) + "], got " + gates_x.shape().ToString());
  SSC_CHECK_MSG(episode_start.empty() || static_cast<int64_t>(episode_start.size()) == rows,
                "LstmSequence episode_start has " + std::to_string(episode_start.size()) + " flags for " +
                    std::to_string(rows) + " rows");
  // Output rows: h_t for every step, then c_last.
  nn::Tensor out = g.NewNode({rows + batch, hidden}, {gates_x, w_h, h0, c0}, &LstmSequenceBackward);
  nn::Node& n = g.node(out);
  n.iparam[0] = steps;
  n.iparam[1] = batch;
  n.iparam[2] = hidden;
  n.aux = g.arena().AllocFloats(LstmSaved::Floats(rows, hidden));
  n.iaux = nullptr;
  if (!episode_start.empty()) {
    n.iaux = g.arena().AllocInts(rows);
    for (int64_t r = 0; r < rows; ++r) n.iaux[r] = episode_start[static_cast<size_t>(r)] != 0;
  }
  const LstmSaved s(n.aux, rows, hidden);
  const int32_t* start = n.iaux;
  float* h_out = n.value;
  const nn::kernels::Table& kt = nn::kernels::Active();
  const size_t row_bytes = static_cast<size_t>(hidden) * sizeof(float);
  for (int64_t t = 0; t < steps; ++t) {
    const float* h_prev = t == 0 ? h0.data() : h_out + (t - 1) * batch * hidden;
    const float* c_prev = t == 0 ? c0.data() : s.c + (t - 1) * batch * hidden;
    for (int64_t b = 0; b < batch; ++b) {
      const int64_t r = t * batch + b;
      if (start != nullptr && start[r]) {
        std::memset(s.hprev + r * hidden, 0, row_bytes);
        std::memset(s.cprev + r * hidden, 0, row_bytes);
      } else {
        std::memcpy(s.hprev + r * hidden, h_prev + b * hidden, row_bytes);
        std::memcpy(s.cprev + r * hidden, c_prev + b * hidden, row_bytes);
      }
    }
    float* z = s.acts + t * batch * 4 * hidden;
    std::memcpy(z, gates_x.data() + t * batch * 4 * hidden, static_cast<size_t>(batch * 4 * hidden) * sizeof(float));
    kt.gemm(false, false, batch, 4 * hidden, hidden, s.hprev + t * batch * hidden, hidden, w_h.data(), 4 * hidden,
            /*accumulate=*/true, z, 4 * hidden);
    // The nonlinearities through the vectorised kernels, as nn::Sigmoid and nn::Tanh (so
    // nn::LstmCell) compute them: the scalar expf/tanhf calls were ~4% of the location net's
    // training step (perf: expm1f alone 3.1%).
    for (int64_t b = 0; b < batch; ++b) {
      const int64_t r = t * batch + b;
      float* a = s.acts + r * 4 * hidden;
      kt.logistic(a, a, 2 * hidden);  // i, f
      kt.tanh(a + 2 * hidden, a + 2 * hidden, hidden);
      kt.logistic(a + 3 * hidden, a + 3 * hidden, hidden);
      float* c = s.c + r * hidden;
      const float* cp = s.cprev + r * hidden;
      for (int64_t j = 0; j < hidden; ++j) c[j] = a[hidden + j] * cp[j] + a[j] * a[2 * hidden + j];
      float* tc = s.tanhc + r * hidden;
      kt.tanh(c, tc, hidden);
      for (int64_t j = 0; j < hidden; ++j) h_out[r * hidden + j] = a[3 * hidden + j] * tc[j];
    }
  }
  std::memcpy(h_out + rows * hidden, s.c + (rows - batch) * hidden, static_cast<size_t>(batch) * row_bytes);
  LstmSequenceOutputs res;
  res.h = nn::Slice(out, 0, 0, rows);
  res.h_last = nn::Slice(out, 0, rows - batch, batch);
  res.c_last = nn::Slice(out, 0, rows, batch);
  return res;
}

}  // namespace ssc::models
