// Ops the models need that common/nn does not have (yet). Same contract as nn's ops: forward
// now, backward recorded next to it (plain += into the inputs' gradients); each has a
// gradient check in tests/unit/models.
#pragma once

#include <cstdint>
#include <span>

#include "common/nn/nn.h"

namespace ssc::models {

// Element-wise tan(x); d/dx = 1 + tan(x)^2. For the inverse of the atan goal squashing.
nn::Tensor Tan(nn::Tensor x);

// A whole LSTM unroll as one op, for the solver's training step: T steps over B sequences,
// backpropagation through time inside. Compared with T nn::LstmCell calls it records one node
// instead of ~15 per step, and its backward does the weight gradient as one GEMM over all
// T*B rows instead of T rank-B updates.
//
//   gates_x  [T*B, 4H]  x_t W_x + b for every step (time-major rows), gate blocks (i, f, g, o)
//   w_h      [H, 4H]    the recurrent weights
//   h0, c0   [B, H]     the state before step 0
//   episode_start [T*B] (or empty): nonzero zeroes that sequence's state before step t
// Per step: h, c <- keep * (h, c); z = gates_x[t] + h W_h; i, f, o = sigmoid, g = tanh;
// c = f c + i g; h = o tanh(c) (the nn::LstmCell equations).
struct LstmSequenceOutputs {
  nn::Tensor h;       // [T*B, H] h_t of every step (time-major rows)
  nn::Tensor h_last;  // [B, H]
  nn::Tensor c_last;  // [B, H]
};
LstmSequenceOutputs LstmSequence(nn::Tensor gates_x, nn::Tensor w_h, nn::Tensor h0, nn::Tensor c0, int64_t steps,
                                 std::span<const uint8_t> episode_start);

}  // namespace ssc::models
