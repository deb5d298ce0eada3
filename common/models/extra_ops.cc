#include "common/models/extra_ops.h"

#include <cmath>

namespace ssc::models {
namespace {

void TanBackward(nn::Graph& g, nn::Node& n) {
  nn::Node& x = g.node(n.inputs[0]);
  if (!x.requires_grad) return;
  const int64_t size = n.shape.size();
  for (int64_t i = 0; i < size; ++i) x.grad[i] += n.grad[i] * (1.f + n.value[i] * n.value[i]);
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

}  // namespace ssc::models
