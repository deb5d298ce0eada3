// The solver learner process (IMPALA with V-trace): takes batches of learner.batch_size
// validated trajectories from any actors, one RMSProp update per batch on the loss of
// impala_loss.h, publishes versioned parameters (version = update count, continuing across
// --resume) every learner.publish_every updates, checkpoints atomically every
// learner.checkpoint_interval_s and at shutdown.
//
// Trajectories with policy_version < 0 (actors acting before they had learner parameters)
// are never trained on; they are counted as rejected "unknown_version". It also reads the
// episode results to report success by goal source (and eval success) against updates.
#pragma once

#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc::solver {

struct LearnerFlags {
  bool resume = false;  // continue from the newest valid checkpoint (an error if there is none)
};

Status RunSolverLearner(const Config& cfg, const LearnerFlags& flags);

}  // namespace ssc::solver
