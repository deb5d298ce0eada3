// The solver's training step without any transport: the net, its parameters, RMSProp, and
// the IMPALA loss over a TrajectoryBatch; checkpoints of all of it. solver_learner feeds it
// from DDS; tests and benchmarks feed it directly.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/solver_net.h"
#include "common/nn/nn.h"
#include "solver_learner/batch.h"
#include "solver_learner/impala_loss.h"

namespace ssc::solver {

// The defaults are those of the learner.* keys (trainer_keys.cc).
struct TrainerOptions {
  ImpalaLossOptions loss;
  nn::RmsPropOptions rmsprop{.learning_rate = 2e-4f, .decay = 0.99f, .epsilon = 0.01f};
  float grad_clip = 40.0f;  // global norm; <= 0: off
  // Learning rate rmsprop.learning_rate * max(0, 1 - updates / lr_anneal_updates) (IMPALA's
  // linear schedule); 0: constant.
  int64_t lr_anneal_updates = 0;
  // learner.* keys (learning rate and its schedule, RMSProp, clip, discount, costs, V-trace clips,
  // the time-limit bootstrap).
  static Result<TrainerOptions> FromConfig(const Config& cfg);
};

// The learner.* keys TrainerOptions reads (trainer_keys.cc).
const ConfigTable<TrainerOptions>& TrainerKeys();

struct UpdateStats {
  ImpalaLoss loss;  // loss.total is only valid until the next update
  float total_loss = 0.f;
  float grad_norm = 0.f;  // before clipping
  float learning_rate = 0.f;  // the step's (annealed) learning rate
};

class SolverTrainer {
 public:
  SolverTrainer(const models::SolverNetConfig& net_config, const TrainerOptions& options, uint64_t seed);

  // One update on `batch` (its shape must match the net: a programmer error otherwise).
  UpdateStats Update(const TrajectoryBatch& batch);

  // Counters continue across checkpoints.
  int64_t updates() const { return updates_; }
  int64_t frames() const { return frames_; }
  // The learning rate of the next update (the schedule at updates()).
  float learning_rate() const;
  nn::ParamStore& store() { return store_; }
  const models::SolverNet& net() const { return net_; }
  const models::SolverNetConfig& net_config() const { return net_.config(); }

  nn::Checkpoint MakeCheckpoint() const;
  // Restores parameters, optimizer state and counters (unchanged on error).
  Status Restore(const nn::Checkpoint& ckpt);

 private:
  TrainerOptions options_;
  nn::ParamStore store_;  // before net_: the net registers into it
  models::SolverNet net_;
  nn::RmsProp optimizer_;
  nn::Graph graph_;
  int64_t updates_ = 0;
  int64_t frames_ = 0;
};

}  // namespace ssc::solver
