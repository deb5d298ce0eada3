#include "common/nn/graph.h"

#include <Eigen/Core>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <ostream>
#include <sstream>

#include "common/base/log.h"
#include "common/nn/kernels.h"
#include "common/nn/params.h"

namespace ssc::nn {

std::string Shape::ToString() const {
  std::ostringstream os;
  os << "[";
  for (int i = 0; i < rank_; ++i) os << (i ? "," : "") << dims_[i];
  os << "]";
  return os.str();
}

std::ostream& operator<<(std::ostream& os, const Shape& s) { return os << s.ToString(); }

const Shape& Tensor::shape() const { return graph_->node(id_).shape; }
bool Tensor::requires_grad() const { return graph_->node(id_).requires_grad; }
float* Tensor::data() const { return graph_->node(id_).value; }
float* Tensor::grad() const { return graph_->node(id_).grad; }
MatrixMap Tensor::GradMatrix() const {
  SSC_CHECK_MSG(grad() != nullptr, "tensor has no gradient");
  return MatrixMap(grad(), shape().rows(), shape().last());
}

void Arena::Free::operator()(void* p) const { std::free(p); }

void* Arena::Alloc(int64_t bytes) {
  SSC_CHECK_GE(bytes, 0);
  // Never hand out a null or zero-size buffer; round up to whole cache lines.
  const int64_t need = std::max<int64_t>(64, (bytes + 63) / 64 * 64);
  if (cursor_ < slots_.size()) {
    Slot& slot = slots_[cursor_++];
    if (slot.capacity < need) {
      allocated_bytes_ -= slot.capacity;
      slot.ptr.reset(std::aligned_alloc(64, static_cast<size_t>(need)));
      SSC_CHECK_MSG(slot.ptr != nullptr, "out of memory");
      slot.capacity = need;
      allocated_bytes_ += need;
    }
    return slot.ptr.get();
  }
  Slot slot;
  slot.ptr.reset(std::aligned_alloc(64, static_cast<size_t>(need)));
  SSC_CHECK_MSG(slot.ptr != nullptr, "out of memory");
  slot.capacity = need;
  allocated_bytes_ += need;
  slots_.push_back(std::move(slot));
  ++cursor_;
  return slots_.back().ptr.get();
}

float* Arena::Scratch(int slot, int64_t floats) {
  SSC_CHECK(slot >= 0 && slot < kScratchSlots);
  Slot& s = scratch_[slot];
  const int64_t need = std::max<int64_t>(64, (floats * 4 + 63) / 64 * 64);
  if (s.capacity < need) {
    allocated_bytes_ -= s.capacity;
    s.ptr.reset(std::aligned_alloc(64, static_cast<size_t>(need)));
    SSC_CHECK_MSG(s.ptr != nullptr, "out of memory");
    s.capacity = need;
    allocated_bytes_ += need;
  }
  return static_cast<float*>(s.ptr.get());
}

void Graph::Reset() {
  nodes_.clear();
  arena_.Reset();
  backward_done_ = false;
}

Tensor Graph::NewNode(const Shape& shape, std::initializer_list<Tensor> inputs, BackwardFn backward) {
  Node n;
  n.shape = shape;
  n.value = arena_.AllocFloats(shape.size());
  SSC_CHECK_LE(static_cast<int>(inputs.size()), Node::kMaxInputs);
  bool any = false;
  for (const Tensor& t : inputs) {
    SSC_CHECK_MSG(t.graph() == this, "op input belongs to another graph (or is empty)");
    n.inputs[n.num_inputs++] = t.id();
    any = any || node(t.id()).requires_grad;
  }
  n.requires_grad = grad_enabled_ && any && backward != nullptr;
  n.backward = n.requires_grad ? backward : nullptr;
  nodes_.push_back(n);
  return Tensor(this, static_cast<int32_t>(nodes_.size() - 1));
}

Tensor Graph::NewView(Tensor input, const Shape& shape, int64_t offset) {
  SSC_CHECK_MSG(input.graph() == this, "op input belongs to another graph (or is empty)");
  const Node& in = node(input.id());
  SSC_CHECK_LE(offset + shape.size(), in.shape.size());
  Node n;
  n.shape = shape;
  n.value = in.value + offset;
  n.requires_grad = in.requires_grad;
  n.view_of = input.id();
  n.view_offset = offset;
  n.inputs[n.num_inputs++] = input.id();
  nodes_.push_back(n);
  return Tensor(this, static_cast<int32_t>(nodes_.size() - 1));
}

Tensor Graph::Input(const Shape& shape) {
  Node n;
  n.shape = shape;
  n.value = arena_.AllocFloats(shape.size());
  nodes_.push_back(n);
  return Tensor(this, static_cast<int32_t>(nodes_.size() - 1));
}

Tensor Graph::Constant(const Shape& shape, std::span<const float> values) {
  SSC_CHECK_EQ(static_cast<int64_t>(values.size()), shape.size());
  Tensor t = Input(shape);
  if (!values.empty()) std::memcpy(t.data(), values.data(), values.size() * sizeof(float));
  return t;
}

Tensor Graph::Full(const Shape& shape, float value) {
  Tensor t = Input(shape);
  std::fill_n(t.data(), shape.size(), value);
  return t;
}

Tensor Graph::Variable(const Shape& shape, std::span<const float> values) {
  Tensor t = Constant(shape, values);
  node(t).requires_grad = grad_enabled_;
  return t;
}

Tensor Graph::Param(ParamStore& store, int index) {
  SSC_CHECK(index >= 0 && index < store.size());
  Node n;
  n.shape = store.entry(index).shape;
  n.value = store.value(index);
  if (grad_enabled_) {
    n.requires_grad = true;
    n.grad = store.grad(index);
    n.grad_ready = true;  // parameter gradients accumulate across steps until ZeroGrad()
  }
  nodes_.push_back(n);
  return Tensor(this, static_cast<int32_t>(nodes_.size() - 1));
}

float* Graph::EnsureGrad(Node& input) {
  Node* root = &input;
  while (root->view_of >= 0) root = &node(root->view_of);
  if (!root->grad_ready) {
    std::memset(root->grad, 0, static_cast<size_t>(root->shape.size()) * sizeof(float));
    root->grad_ready = true;
  }
  return input.grad;
}

bool Graph::GradForAssign(Node& input) {
  if (input.view_of >= 0 || input.grad_ready) {
    EnsureGrad(input);
    return false;
  }
  input.grad_ready = true;
  return true;
}

void Graph::Backward(Tensor loss) {
  SSC_CHECK_MSG(loss.graph() == this, "loss belongs to another graph");
  SSC_CHECK_MSG(!backward_done_, "Backward() called twice without Reset()");
  SSC_CHECK_EQ(loss.size(), 1);
  SSC_CHECK_MSG(loss.requires_grad(), "loss does not depend on any parameter or variable (or gradients are disabled)");
  backward_done_ = true;
  const int32_t last = loss.id();
  for (int32_t i = 0; i <= last; ++i) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (!n.requires_grad || n.grad != nullptr) continue;
    if (n.view_of >= 0) {
      n.grad = node(n.view_of).grad + n.view_offset;
    } else {
      n.grad = arena_.AllocFloats(n.shape.size());  // uninitialised until first use
      n.grad_ready = false;
    }
  }
  EnsureGrad(node(last))[0] += 1.f;
  for (int32_t i = last; i >= 0; --i) {
    Node& n = nodes_[static_cast<size_t>(i)];
    // A node nothing wrote a gradient to does not lead to the loss: its gradient is zero.
    if (!n.requires_grad || n.backward == nullptr || !n.grad_ready) continue;
    if (!n.assigns_grads) {
      for (int k = 0; k < n.num_inputs; ++k) {
        Node& in = node(n.inputs[k]);
        if (in.requires_grad) EnsureGrad(in);
      }
    }
    n.backward(*this, n);
  }
  // Tensors off the path to the loss: zero gradient, readable like the others.
  for (int32_t i = 0; i <= last; ++i) {
    Node& n = nodes_[static_cast<size_t>(i)];
    if (n.requires_grad) EnsureGrad(n);
  }
}

namespace {
std::atomic<int> g_num_threads{1};
}  // namespace

void SetNumThreads(int n) {
  SSC_CHECK_GE(n, 1);
  g_num_threads = n;
  Eigen::setNbThreads(n);
  // Every process sets its thread count once at start-up, with its log open: the kernel path
  // it runs (kernels.h) goes in the log there, once.
  static std::once_flag logged;
  std::call_once(logged, [] { log::Info("{}", kernels::Describe()); });
}

int NumThreads() { return g_num_threads; }

}  // namespace ssc::nn
