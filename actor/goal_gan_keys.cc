// The Goal GAN goal source's keys: goal_gan.* of GoalGanSourceOptions (goal_gan_goal_source.h),
// whose member initializers are the defaults (paper appendix D). The keys both sides read
// (goal_gan.attempts, r_min, r_max) and the nets' sizes are in common/models/setter_models_keys.cc.
#include "actor/goal_gan_goal_source.h"
#include "common/base/config_table.h"

namespace ssc::actor {

Result<GoalGanSourceOptions> GoalGanSourceOptions::FromConfig(const Config& config) {
  return GoalGanSourceKeys().Read(config);
}

const ConfigTable<GoalGanSourceOptions>& GoalGanSourceKeys() {
  using O = GoalGanSourceOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the Goal GAN goal source (actor/goal_gan_keys.cc)")
          .Field("goal_gan.memory_size", &O::memory_size, InRange("[1,100000000]"),
                 "goals each actor's Goal GAN memory holds; a full one replaces a random goal (paper appendix D: 10000)")
          .Field("goal_gan.memory_insert_probability", &O::memory_insert_probability, InRange("[0,1]"),
                 "probability that a generated goal enters the memory once its first attempt ends (paper appendix D: "
                 "0.01)")
          .Field("goal_gan.memory_fraction", &O::memory_fraction, InRange("[0,1]"),
                 "fraction of new goals drawn from the memory (when it holds any), the rest from the newest generator "
                 "(paper appendix D: 1/3)");
  return table;
}

namespace {
const ConfigRegistrar kGoalGanSourceKeys(GoalGanSourceKeys());
}  // namespace

}  // namespace ssc::actor
