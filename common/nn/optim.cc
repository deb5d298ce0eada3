#include "common/nn/optim.h"

#include <cmath>

namespace ssc::nn {

float GlobalNorm(std::span<const float> v) {
  double s = 0.0;
  for (float x : v) s += static_cast<double>(x) * x;
  return static_cast<float>(std::sqrt(s));
}

float ClipGradNorm(std::span<float> grads, float max_norm) {
  const float norm = GlobalNorm(grads);
  if (max_norm > 0.f && norm > max_norm) {
    const float scale = max_norm / norm;
    for (float& g : grads) g *= scale;
  }
  return norm;
}

RmsProp::RmsProp(const ParamStore& store, RmsPropOptions options)
    : options_(options), ms_(static_cast<size_t>(store.num_floats()), options.initial_ms) {
  SSC_CHECK(options.decay >= 0.f && options.decay < 1.f);
  SSC_CHECK_GT(options.epsilon, 0.f);
}

void RmsProp::Step(ParamStore& store) {
  SSC_CHECK_EQ(static_cast<size_t>(store.num_floats()), ms_.size());
  float* p = store.values().data();
  const float* g = store.grads().data();
  float* ms = ms_.data();
  const float decay = options_.decay, one_minus = 1.f - options_.decay;
  const float lr = options_.learning_rate, eps = options_.epsilon;
  const size_t n = ms_.size();
  for (size_t i = 0; i < n; ++i) {
    ms[i] = decay * ms[i] + one_minus * g[i] * g[i];
    p[i] -= lr * g[i] / std::sqrt(ms[i] + eps);
  }
  ++steps_;
}

Status RmsProp::LoadState(int64_t steps, std::span<const float> slots) {
  if (slots.size() != ms_.size())
    return InvalidArgument("rmsprop state size mismatch: expected " + std::to_string(ms_.size()) + " floats, got " +
                           std::to_string(slots.size()));
  if (steps < 0) return InvalidArgument("rmsprop state has negative step count");
  ms_.assign(slots.begin(), slots.end());
  steps_ = steps;
  return Status::Ok();
}

Adam::Adam(const ParamStore& store, AdamOptions options)
    : options_(options),
      m_(static_cast<size_t>(store.num_floats()), 0.f),
      v_(static_cast<size_t>(store.num_floats()), 0.f) {
  SSC_CHECK(options.beta1 >= 0.f && options.beta1 < 1.f);
  SSC_CHECK(options.beta2 >= 0.f && options.beta2 < 1.f);
}

void Adam::Step(ParamStore& store) {
  SSC_CHECK_EQ(static_cast<size_t>(store.num_floats()), m_.size());
  ++steps_;
  float* p = store.values().data();
  const float* g = store.grads().data();
  const float b1 = options_.beta1, b2 = options_.beta2;
  const double t = static_cast<double>(steps_);
  const float c1 = static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(b1), t)));
  const float c2 = static_cast<float>(1.0 / (1.0 - std::pow(static_cast<double>(b2), t)));
  const float lr = options_.learning_rate, eps = options_.epsilon;
  const size_t n = m_.size();
  for (size_t i = 0; i < n; ++i) {
    m_[i] = b1 * m_[i] + (1.f - b1) * g[i];
    v_[i] = b2 * v_[i] + (1.f - b2) * g[i] * g[i];
    p[i] -= lr * (m_[i] * c1) / (std::sqrt(v_[i] * c2) + eps);
  }
}

std::vector<float> Adam::StateSlots() const {
  std::vector<float> s(m_);
  s.insert(s.end(), v_.begin(), v_.end());
  return s;
}

Status Adam::LoadState(int64_t steps, std::span<const float> slots) {
  if (slots.size() != 2 * m_.size())
    return InvalidArgument("adam state size mismatch: expected " + std::to_string(2 * m_.size()) + " floats, got " +
                           std::to_string(slots.size()));
  if (steps < 0) return InvalidArgument("adam state has negative step count");
  m_.assign(slots.begin(), slots.begin() + static_cast<std::ptrdiff_t>(m_.size()));
  v_.assign(slots.begin() + static_cast<std::ptrdiff_t>(m_.size()), slots.end());
  steps_ = steps;
  return Status::Ok();
}

}  // namespace ssc::nn
