// The tape: a Graph records every op as it runs (value now, backward later) and
// Backward(loss) replays the recorded backward functions in reverse order.
//
// Memory: all values, gradients and saved intermediates come from the graph's Arena. Reset()
// rewinds it; the i-th request of the next step gets the i-th buffer of the previous step
// back when it is large enough, so a training loop of fixed shapes stops allocating after
// its first step.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/nn/tensor.h"

namespace ssc::nn {

class ParamStore;

// Hands out 64-byte aligned buffers, reused across Reset() by request order.
class Arena {
 public:
  Arena() = default;
  Arena(const Arena&) = delete;
  Arena& operator=(const Arena&) = delete;

  float* AllocFloats(int64_t n) { return static_cast<float*>(Alloc(n * 4)); }
  int32_t* AllocInts(int64_t n) { return static_cast<int32_t*>(Alloc(n * 4)); }
  void* Alloc(int64_t bytes);
  // Rewinds: the next requests reuse the buffers of this round in order.
  void Reset() { cursor_ = 0; }
  // Short-lived scratch shared by all ops: buffer `slot` (0..kScratchSlots-1), at least
  // `floats` long, valid until the next Scratch call with the same slot. Grows to the largest
  // request and stays (so it is stable after the first step too).
  static constexpr int kScratchSlots = 5;
  float* Scratch(int slot, int64_t floats);
  // Total bytes currently held (the figure that must stop growing).
  int64_t allocated_bytes() const { return allocated_bytes_; }
  int64_t num_buffers() const { return static_cast<int64_t>(slots_.size()); }

 private:
  struct Free {
    void operator()(void* p) const;
  };
  struct Slot {
    std::unique_ptr<void, Free> ptr;
    int64_t capacity = 0;
  };
  std::vector<Slot> slots_;
  Slot scratch_[kScratchSlots];
  size_t cursor_ = 0;
  int64_t allocated_bytes_ = 0;
};

struct Node;
using BackwardFn = void (*)(Graph& g, Node& node);

// One recorded op. Ops keep their parameters in the small fixed fields (no allocation).
struct Node {
  Shape shape;
  float* value = nullptr;
  float* grad = nullptr;
  bool requires_grad = false;
  // The gradient buffer holds valid values (zeroed or written). Buffers are handed out
  // uninitialised so that the first backward writing a whole gradient can assign instead of
  // zero-then-add (Graph::GradForAssign).
  bool grad_ready = false;
  // A view shares its input's value and gradient (at view_offset); it needs no backward.
  int32_t view_of = -1;
  int64_t view_offset = 0;
  BackwardFn backward = nullptr;
  static constexpr int kMaxInputs = 5;
  int32_t inputs[kMaxInputs] = {-1, -1, -1, -1, -1};
  int num_inputs = 0;
  int64_t iparam[4] = {0, 0, 0, 0};
  float fparam[2] = {0.f, 0.f};
  // Contract for backward functions: they add (+=) into input.grad, which the graph zeroes
  // before the call. An op that sets assigns_grads instead prepares its inputs itself with
  // Graph::GradForAssign / EnsureGrad (to assign on first write and skip the zeroing).
  bool assigns_grads = false;
  // Saved intermediates (arena memory), op-specific.
  float* aux = nullptr;
  int32_t* iaux = nullptr;
  // Variable-arity ops (concat) keep their input ids here (arena memory).
  int32_t* extra_inputs = nullptr;
};

class Graph {
 public:
  Graph() = default;
  Graph(const Graph&) = delete;
  Graph& operator=(const Graph&) = delete;

  // Forgets all nodes (handles become invalid) and rewinds the arena. Call once per step.
  void Reset();

  // With gradients disabled nothing is recorded for backward and no gradient buffers exist:
  // the mode for inference (actors). Default: enabled.
  void SetGradEnabled(bool enabled) { grad_enabled_ = enabled; }
  bool grad_enabled() const { return grad_enabled_; }

  // --- Leaves ---
  // An uninitialised tensor to fill through data() (observations, targets...). No gradient.
  Tensor Input(const Shape& shape);
  // A copy of `values` (size must match). No gradient.
  Tensor Constant(const Shape& shape, std::span<const float> values);
  Tensor Full(const Shape& shape, float value);
  // A view of parameter `index` of `store` (no copy). With gradients enabled its gradient is
  // accumulated (+=) into store.grads(); call store.ZeroGrad() before each step.
  Tensor Param(ParamStore& store, int index);
  // A leaf that owns a copy of `values` and does receive a gradient (tests, probes).
  Tensor Variable(const Shape& shape, std::span<const float> values);

  // Runs the backward pass from a single-element `loss` (seed gradient 1). Gradients of
  // every tensor that requires one are available through Tensor::grad() afterwards.
  // May be called once per Reset().
  void Backward(Tensor loss);

  // --- For op implementations (ops*.cc) ---
  // Appends a node with a fresh value buffer; requires_grad = grad_enabled && any input does.
  Tensor NewNode(const Shape& shape, std::initializer_list<Tensor> inputs, BackwardFn backward);
  // A view of `input` (shares value and gradient) at `offset` elements.
  Tensor NewView(Tensor input, const Shape& shape, int64_t offset);
  // For backward functions, before touching input.grad: zeroes it on first use (for views:
  // their root's buffer). Returns input.grad.
  float* EnsureGrad(Node& input);
  // True if the caller is the first writer and must assign (=) every element of
  // input.grad; false if it must accumulate (+=, the buffer is then valid).
  bool GradForAssign(Node& input);
  Node& node(int32_t id) { return nodes_[static_cast<size_t>(id)]; }
  const Node& node(int32_t id) const { return nodes_[static_cast<size_t>(id)]; }
  Node& node(Tensor t) { return node(t.id()); }
  Arena& arena() { return arena_; }
  int64_t num_nodes() const { return static_cast<int64_t>(nodes_.size()); }

 private:
  std::vector<Node> nodes_;
  Arena arena_;
  bool grad_enabled_ = true;
  bool backward_done_ = false;
};

// Disables gradients of `g` for the guard's lifetime.
class NoGradGuard {
 public:
  explicit NoGradGuard(Graph& g) : g_(g), prev_(g.grad_enabled()) { g_.SetGradEnabled(false); }
  ~NoGradGuard() { g_.SetGradEnabled(prev_); }
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  Graph& g_;
  bool prev_;
};

// Number of threads the library's own kernels and Eigen may use (default 1 per process). The
// first call also logs which kernel path runs ("nn kernels: avx512 (...)", kernels.h).
void SetNumThreads(int n);
int NumThreads();

}  // namespace ssc::nn
