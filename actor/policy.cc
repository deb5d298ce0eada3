#include "actor/policy.h"

#include <algorithm>
#include <cmath>

#include "common/models/solver_net.h"
#include "common/nn/nn.h"

namespace ssc::actor {
namespace {

class ModelPolicy final : public SolverPolicy {
 public:
  ModelPolicy(const models::SolverNetConfig& c, int batch, uint64_t seed) : net_(c, store_), batch_(batch) {
    store_.Initialize(seed);
    hash_ = store_.layout_hash();
  }
  int state_size() const override { return net_.state_size(); }
  int num_actions() const override { return net_.config().num_actions; }
  uint64_t layout_hash() const override { return hash_; }
  size_t num_params() const override { return static_cast<size_t>(store_.num_floats()); }
  Status Load(std::span<const float> blob, uint64_t layout_hash) override {
    return store_.LoadSnapshot(blob, layout_hash);
  }
  void Step(std::span<const uint8_t> obs, std::span<const float> goals, std::span<const uint8_t> episode_start,
            std::span<float> state, std::span<float> logits, std::span<float> values) override {
    net_.Step(batch_, obs, goals, state, episode_start, logits, values, state);
  }

 private:
  nn::ParamStore store_;  // before net_: the net registers into it
  models::SolverNet net_;
  int batch_;
  uint64_t hash_ = 0;
};

}  // namespace

Result<std::unique_ptr<SolverPolicy>> SolverPolicy::Create(const Config& cfg, const env::EnvSpec& spec, int batch,
                                                           uint64_t seed) {
  SSC_ASSIGN_OR_RETURN(models::SolverNetConfig c,
                       models::SolverNetConfig::FromConfig(cfg, spec.height, spec.width, spec.channels,
                                                           spec.num_actions, spec.goal.dim, spec.goal.low,
                                                           spec.goal.high));
  return std::unique_ptr<SolverPolicy>(new ModelPolicy(c, batch, seed));
}

int SampleAction(std::span<const float> logits, double u01, double temperature) {
  const int A = static_cast<int>(logits.size());
  const auto top = std::max_element(logits.begin(), logits.end());
  const double inv = temperature > 0.0 ? 1.0 / temperature : 0.0;
  if (!(temperature > 0.0 && std::isfinite(inv))) return static_cast<int>(top - logits.begin());
  const float mx = *top;
  double total = 0.0;
  for (float x : logits) total += std::exp(static_cast<double>(x - mx) * inv);
  double u = u01 * total;
  for (int a = 0; a < A; ++a) {
    u -= std::exp(static_cast<double>(logits[static_cast<size_t>(a)] - mx) * inv);
    if (u < 0.0) return a;
  }
  return A - 1;
}

}  // namespace ssc::actor
