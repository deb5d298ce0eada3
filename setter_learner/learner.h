// The setter learner process (paper appendix A.2, "Setter-Learner loop"): takes the actors'
// episode results into a bounded replay (eval episodes never enter it), and per step trains the
// judge, the desirability critic (when on) and the setter on one batch sampled from it
// (setter/setter_trainer.h); publishes versioned setter parameters (version = step count,
// continuing across --resume) every setter.publish_every steps, checkpoints atomically, and
// writes the setter's density over the goal box every setter.density_every_updates steps
// (runs/<name>/setter_density.jsonl, for the curriculum heat map).
//
// Pacing: at most setter.replay_ratio steps per setter.batch_size newly received results, so
// the setter trains continuously from the replay while results arrive, without overfitting
// a stalled stream.
#pragma once

#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc::setter {

struct LearnerFlags {
  bool resume = false;  // continue from the newest valid checkpoint (an error if there is none)
};

Status RunSetterLearner(const Config& cfg, const LearnerFlags& flags);

}  // namespace ssc::setter
