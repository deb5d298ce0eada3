// The solver net as an actor uses it: batched, no-grad inference over K environments, and
// parameter snapshots applied from the learner. Wraps common/models.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "common/base/config.h"
#include "common/base/status.h"
#include "env/env_spec.h"

namespace ssc::actor {

class SolverPolicy {
 public:
  // Builds the net of the config (solver.*) for `spec`, for batches of `batch` environments,
  // with initial parameters from `seed`.
  static Result<std::unique_ptr<SolverPolicy>> Create(const Config& cfg, const env::EnvSpec& spec, int batch,
                                                      uint64_t seed);
  virtual ~SolverPolicy() = default;

  virtual int state_size() const = 0;  // S = 2 * lstm (h then c)
  virtual int num_actions() const = 0;
  virtual uint64_t layout_hash() const = 0;
  virtual size_t num_params() const = 0;
  // Replaces the parameters (checks size and layout hash; unchanged on error).
  virtual Status Load(std::span<const float> blob, uint64_t layout_hash) = 0;

  // One step for all K environments: obs [K, H, W, C] uint8, goals [K, G], episode_start [K]
  // (resets the state of those rows first), state [K, S] in/out -> logits [K, A], values [K].
  virtual void Step(std::span<const uint8_t> obs, std::span<const float> goals,
                    std::span<const uint8_t> episode_start, std::span<float> state, std::span<float> logits,
                    std::span<float> values) = 0;
};

// An action drawn from softmax(logits / temperature) by one uniform draw u01 in [0, 1);
// temperature 0 (or one so small that 1 / temperature overflows) is the most likely action, the
// first of ties. What the actor acts with (temperature 1) and what solver_eval evaluates with.
int SampleAction(std::span<const float> logits, double u01, double temperature = 1.0);

}  // namespace ssc::actor
