// The ops. Each op runs its forward now and records its backward (next to it, in ops*.cc).
// All inputs must belong to the same Graph. Shape errors are programmer errors (SSC_CHECK).
//
// Broadcasting (Add, Sub, Mul, Div, Minimum, Maximum): both operands are seen as
// [rows, last] matrices; an operand may be the full shape, a row vector ([D] or [1,D]:
// the same for every row), a column ([N,1]: one value per row) or a scalar ([1]). The
// result has the larger shape.
#pragma once

#include <cstdint>
#include <span>

#include "common/nn/graph.h"
#include "common/nn/tensor.h"

namespace ssc::nn {

// --- Linear algebra ---
Tensor MatMul(Tensor a, Tensor b);              // [N,K] x [K,M] -> [N,M]
Tensor Linear(Tensor x, Tensor w, Tensor b);    // x [..,K], w [K,M], b [M] -> [..,M]
Tensor Linear(Tensor x, Tensor w);              // no bias

// --- Broadcasting binary ops ---
Tensor Add(Tensor a, Tensor b);
Tensor Sub(Tensor a, Tensor b);
Tensor Mul(Tensor a, Tensor b);
Tensor Div(Tensor a, Tensor b);
Tensor Minimum(Tensor a, Tensor b);  // gradient goes to a where a <= b (ties: a)
Tensor Maximum(Tensor a, Tensor b);  // gradient goes to a where a >= b (ties: a)

// --- Scalar ops ---
Tensor Scale(Tensor x, float s);       // s * x
Tensor AddScalar(Tensor x, float s);   // x + s
Tensor Neg(Tensor x);
Tensor Reciprocal(Tensor x);           // 1 / x
Tensor Clip(Tensor x, float lo, float hi);  // gradient 0 outside [lo, hi]

// --- Shape ops ---
Tensor Reshape(Tensor x, const Shape& shape);  // a view; sizes must match
// Concatenation along axis 0 (stacking time steps / batches) or the last axis (-1).
Tensor Concat(std::span<const Tensor> xs, int axis);
Tensor Concat(std::initializer_list<Tensor> xs, int axis);
// [start, start+len) along axis 0 (a view) or the last axis (-1, a copy).
Tensor Slice(Tensor x, int axis, int64_t start, int64_t len);
Tensor StopGradient(Tensor x);  // same value, no gradient flows back

// --- Reductions ---
Tensor Sum(Tensor x);        // -> [1]
Tensor Mean(Tensor x);       // -> [1]
Tensor SumLast(Tensor x);    // over the last axis, kept: [..,D] -> [..,1]
Tensor MeanLast(Tensor x);   // over the last axis, kept: [..,D] -> [..,1]

// --- Element-wise ---
Tensor Exp(Tensor x);
Tensor Log(Tensor x);
Tensor Sqrt(Tensor x);
Tensor Square(Tensor x);
Tensor Abs(Tensor x);         // subgradient 0 at 0
Tensor Relu(Tensor x);        // subgradient 0 at 0
Tensor LeakyRelu(Tensor x, float slope);
Tensor Tanh(Tensor x);
Tensor Sigmoid(Tensor x);
Tensor Atan(Tensor x);
Tensor Softplus(Tensor x);    // log(1 + e^x), stable
Tensor LogSigmoid(Tensor x);  // -softplus(-x), stable

// --- Losses and distributions (over the last axis) ---
Tensor LogSoftmax(Tensor logits);           // [N,A] -> [N,A], stable
Tensor Softmax(Tensor logits);              // [N,A] -> [N,A]
Tensor CategoricalEntropy(Tensor logits);   // [N,A] -> [N,1]: -sum p log p
// log pi(a_n) = log_softmax(logits)[n, actions[n]]: [N,A] -> [N,1]. actions are copied.
Tensor LogProbOf(Tensor logits, std::span<const int32_t> actions);
// x[n, index[n]]: [N,D] -> [N,1]. index is copied.
Tensor Gather(Tensor x, std::span<const int32_t> index);
Tensor SquaredError(Tensor pred, Tensor target);  // element-wise (pred - target)^2
// Element-wise max(z,0) - z*y + log(1 + e^-|z|), labels y in [0,1] (same shape as logits).
Tensor SigmoidCrossEntropyWithLogits(Tensor logits, Tensor labels);

// --- Convolutional ---
// 3x3, stride 1, zero padding 1, NHWC. x [N,H,W,C], w [9*C, Cout] with rows ordered
// (ky, kx, c) (i.e. w viewed as [3,3,C,Cout]), b [Cout] -> [N,H,W,Cout].
Tensor Conv2d3x3(Tensor x, Tensor w, Tensor b);
// Conv2d3x3(Relu(x), w, b) in one op: the ReLU is applied while the input is padded, so no
// ReLU output or its gradient is stored (the residual blocks' [relu, conv] pairs).
Tensor ReluConv2d3x3(Tensor x, Tensor w, Tensor b);
// Max over 3x3 windows, stride 2, padding 1 (padding never wins), NHWC:
// [N,H,W,C] -> [N,(H-1)/2+1,(W-1)/2+1,C]. Ties: the first element in (ky,kx) order wins.
Tensor MaxPool3x3s2(Tensor x);

// --- Recurrent ---
struct LstmState {
  Tensor h;  // [B,H]
  Tensor c;  // [B,H]
};
// One LSTM step. x [B,I], state h,c [B,H], w [I+H, 4H] (rows: x then h), b [4H] with gate
// blocks ordered (i, f, g, o): i,f,o = sigmoid, g = tanh, c' = f*c + i*g, h' = o*tanh(c').
// Episode starts: pass Mul(state, 1 - reset[B,1]).
LstmState LstmCell(Tensor x, LstmState state, Tensor w, Tensor b);

// Operators for readability.
inline Tensor operator+(Tensor a, Tensor b) { return Add(a, b); }
inline Tensor operator-(Tensor a, Tensor b) { return Sub(a, b); }
inline Tensor operator*(Tensor a, Tensor b) { return Mul(a, b); }
inline Tensor operator/(Tensor a, Tensor b) { return Div(a, b); }
inline Tensor operator-(Tensor a) { return Neg(a); }
inline Tensor operator*(float s, Tensor a) { return Scale(a, s); }
inline Tensor operator*(Tensor a, float s) { return Scale(a, s); }
inline Tensor operator+(Tensor a, float s) { return AddScalar(a, s); }
inline Tensor operator+(float s, Tensor a) { return AddScalar(a, s); }
inline Tensor operator-(Tensor a, float s) { return AddScalar(a, -s); }
inline Tensor operator-(float s, Tensor a) { return AddScalar(Neg(a), s); }

}  // namespace ssc::nn
