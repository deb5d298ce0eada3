// The setter_learner process around its training step: keys read by name in learner.cc (its
// loop's cadences, checkpoints and density snapshots).
#include "common/base/config_table.h"

namespace ssc::setter {
namespace {

const PlainConfigTable& LearnerKeys() {
  static const PlainConfigTable table =
      PlainConfigTable("the setter learner's loop (setter_learner/learner_keys.cc)")
          .Key("setter.algorithm", "setter", Choices({"setter", "goal_gan"}),
               "what setter_learner trains: setter (judge + RealNVP setter, paper section 3) or goal_gan (the Goal GAN "
               "baseline, paper appendix D; with actor.goal_source goal_gan)")
          .Key("setter.publish_every", 1, InRange("[1,inf]"), "publish setter parameters every N setter steps")
          .Key("setter.max_updates", 0, InRange("[0,inf]"),
               "setter_learner stops after this many setter steps (0: run until stopped)")
          .Key("setter.checkpoint_interval_s", 60.0, InRange("(0,inf)"),
               "seconds between setter checkpoints (and one at shutdown)")
          .Key("setter.keep_checkpoints", 3, InRange("[1,100000]"), "newest setter checkpoints kept on disk")
          .Key("setter.density_every_updates", 0, InRange("[0,inf]"),
               "every N setter steps append the setter's density p(g | f) for f = 0.25, 0.5, 0.75 on a grid over the "
               "goal box to runs/<name>/setter_density.jsonl (2-D goals; 0: off)")
          .Key("setter.density_grid", 32, InRange("[2,512]"), "cells per side of the density grid");
  return table;
}
const ConfigRegistrar kLearnerKeys(LearnerKeys());

}  // namespace
}  // namespace ssc::setter
