// Optimizers over a ParamStore's flat buffers, and global gradient-norm clipping.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/base/status.h"
#include "common/nn/params.h"

namespace ssc::nn {

// Scales grads so that their global L2 norm is at most max_norm; returns the norm before
// clipping. max_norm <= 0 disables clipping (the norm is still returned).
float ClipGradNorm(std::span<float> grads, float max_norm);
float GlobalNorm(std::span<const float> v);

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  // One update of store.values() from store.grads() (grads are not zeroed).
  virtual void Step(ParamStore& store) = 0;
  virtual std::string Kind() const = 0;
  virtual void SetLearningRate(float lr) = 0;
  virtual float learning_rate() const = 0;
  int64_t steps() const { return steps_; }
  // State for checkpoints: steps and slot vectors; Load checks kind and sizes and leaves the
  // optimizer unchanged on error.
  virtual std::vector<float> StateSlots() const = 0;
  virtual Status LoadState(int64_t steps, std::span<const float> slots) = 0;

 protected:
  int64_t steps_ = 0;
};

// RMSProp as in IMPALA/TF (no momentum, not centred):
//   ms = decay * ms + (1 - decay) * g^2
//   p -= lr * g / sqrt(ms + epsilon)        (epsilon INSIDE the square root, as TF)
// ms starts at `initial_ms`: 0 as PyTorch (default); TF1's RMSPropOptimizer starts at 1.
struct RmsPropOptions {
  float learning_rate = 2e-4f;
  float decay = 0.99f;
  float epsilon = 0.1f;
  float initial_ms = 0.f;
};
class RmsProp final : public Optimizer {
 public:
  RmsProp(const ParamStore& store, RmsPropOptions options);
  void Step(ParamStore& store) override;
  std::string Kind() const override { return "rmsprop"; }
  void SetLearningRate(float lr) override { options_.learning_rate = lr; }
  float learning_rate() const override { return options_.learning_rate; }
  std::vector<float> StateSlots() const override { return ms_; }
  Status LoadState(int64_t steps, std::span<const float> slots) override;
  std::span<const float> mean_square() const { return ms_; }

 private:
  RmsPropOptions options_;
  std::vector<float> ms_;
};

// Adam with bias correction:
//   m = b1 m + (1-b1) g; v = b2 v + (1-b2) g^2; t += 1
//   p -= lr * (m / (1-b1^t)) / (sqrt(v / (1-b2^t)) + epsilon)
struct AdamOptions {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};
class Adam final : public Optimizer {
 public:
  Adam(const ParamStore& store, AdamOptions options);
  void Step(ParamStore& store) override;
  std::string Kind() const override { return "adam"; }
  void SetLearningRate(float lr) override { options_.learning_rate = lr; }
  float learning_rate() const override { return options_.learning_rate; }
  // [m..., v...]
  std::vector<float> StateSlots() const override;
  Status LoadState(int64_t steps, std::span<const float> slots) override;

 private:
  AdamOptions options_;
  std::vector<float> m_, v_;
};

}  // namespace ssc::nn
