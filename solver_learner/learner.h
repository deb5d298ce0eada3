// The solver learner process (IMPALA with V-trace): takes batches of learner.batch_size
// validated trajectories from any actors, one RMSProp update per batch on the loss of
// impala_loss.h, publishes versioned parameters (version = update count, continuing across
// --resume) every learner.publish_every updates, checkpoints atomically every
// learner.checkpoint_interval_s and at shutdown.
//
// Flow control: after every take it publishes consumption credits (ssc_credits): per actor run
// what it received and how far that actor may write, so that about learner.credit_batches
// batches circulate over all actors whatever their number (credits.h).
//
// Trajectories with policy_version < 0 (actors acting before they had learner parameters)
// are never trained on; they are counted as rejected "unknown_version". It also reads the
// episode results to report success by goal source (and eval success) against updates.
#pragma once

#include <cstdint>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/status.h"

namespace ssc::solver {

// The learner.* keys of the loop around the training step (learner_keys.cc; the step's own are
// TrainerOptions'); the member initializers are the defaults.
struct LearnerOptions {
  int batch_size = 16;                   // B trajectories per update
  int64_t publish_every = 1;             // updates between parameter publications
  double checkpoint_interval_s = 60.0;   // and one at shutdown
  int64_t max_updates = 0;               // 0: until stopped
  int threads = 1;                       // compute threads
  int64_t checkpoint_every_updates = 0;  // 0: off
  bool update_trace = false;             // one JSON line per update
  int keep_checkpoints = 3;
  // Consumption credits (common/dds/credits.h): trajectories in circulation over all actors, in
  // batches; how often the credits go out when nothing changed; when a silent actor's go.
  double credit_batches = 2.0;
  double credit_heartbeat_s = 0.5;
  double credit_expire_s = 10.0;
};

// The keys LearnerOptions reads (learner_keys.cc).
const ConfigTable<LearnerOptions>& LearnerKeys();

struct LearnerFlags {
  bool resume = false;  // continue from the newest valid checkpoint (an error if there is none)
};

Status RunSolverLearner(const Config& cfg, const LearnerFlags& flags);

}  // namespace ssc::solver
