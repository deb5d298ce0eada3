// The Goal GAN learner's keys: goal_gan.* of GoalGanOptions (goal_gan_trainer.h), whose member
// initializers are the defaults (paper appendix D, Florensa et al. 2017 and their code).
#include "common/base/config_table.h"
#include "setter_learner/goal_gan_trainer.h"

namespace ssc::setter {

Result<GoalGanOptions> GoalGanOptions::FromConfig(const Config& config) {
  SSC_ASSIGN_OR_RETURN(GoalGanOptions o, GoalGanKeys().Read(config));
  if (o.lsgan_a == o.lsgan_b) return InvalidArgument("goal_gan.lsgan_a and goal_gan.lsgan_b must differ");
  return o;
}

const ConfigTable<GoalGanOptions>& GoalGanKeys() {
  using O = GoalGanOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the Goal GAN's training step (setter_learner/goal_gan_keys.cc)")
          .Field("goal_gan.learning_rate", Member(&O::adam, &nn::AdamOptions::learning_rate), InRange("(0,inf)"),
                 "Adam learning rate of the Goal GAN's generator and discriminator (paper appendix D: 5e-4)")
          .Field("goal_gan.batch_size", &O::batch_size, InRange("[1,65536]"),
                 "labelled goals (and as many generated ones) per Goal GAN step (Florensa et al.'s code: 64)")
          .Field("goal_gan.lsgan_a", &O::lsgan_a, InRange("[-100,100]"),
                 "LSGAN target of the discriminator on generated and non-intermediate goals (Florensa et al.: -1)")
          .Field("goal_gan.lsgan_b", &O::lsgan_b, InRange("[-100,100]"),
                 "LSGAN target of the discriminator on intermediate goals (Florensa et al.: 1)")
          .Field("goal_gan.lsgan_c", &O::lsgan_c, InRange("[-100,100]"),
                 "LSGAN target the generator pushes D(G(z)) to (Florensa et al.'s paper: 0; their code: 1)")
          .Field("goal_gan.label_capacity", &O::label_capacity, InRange("[1,100000000]"),
                 "newest labelled goals the Goal GAN trains on (Florensa et al.'s round: 200 new + 100 old goals)")
          .Field("goal_gan.replay_ratio", &O::replay_ratio, InRange("(0,inf)"),
                 "Goal GAN steps per newly labelled goal (Florensa et al.: 300 iterations per round of ~300 goals)")
          .Field("goal_gan.pretrain_steps", &O::pretrain_steps, InRange("[0,1000000]"),
                 "steps on uniform goals over the box, all labelled intermediate, before the first published generator "
                 "(Florensa et al.'s pretrain_uniform: 500)")
          .Field("goal_gan.max_pending", &O::max_pending, InRange("[1,100000000]"),
                 "goals waiting for the rest of their attempts; beyond it the oldest is dropped (counted)");
  return table;
}

namespace {
const ConfigRegistrar kGoalGanKeys(GoalGanKeys());
}  // namespace

}  // namespace ssc::setter
