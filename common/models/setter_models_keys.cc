// judge.*: the sizes and constants of JudgeConfig, goal_gan.*: the Goal GAN's net sizes
// (setter_models.h), whose member initializers are the defaults (paper appendices A.1, D).
#include "common/base/config_table.h"
#include "common/models/setter_models.h"

namespace ssc::models {

const ConfigTable<JudgeConfig>& JudgeKeys() {
  using C = JudgeConfig;
  static const ConfigTable<C> table =
      ConfigTable<C>("the judge (common/models/setter_models_keys.cc)")
          .Field("judge.hidden", &C::hidden, InRange("[1,65536]"), "judge MLP hidden units per layer")
          .Field("judge.layers", &C::layers, InRange("[1,64]"), "judge MLP hidden layers")
          .Field("judge.feature_scale", &C::feature_scale, InRange("[0,inf)"),
                 "constant multiplying the conditioning features before the judge sees them (paper: 1e-6 recoloured "
                 "colour finding, 1e-7 alchemy)")
          .Field("judge.logit_bound", &C::logit_bound, InRange("[0,inf)"),
                 "judge logit J = b tanh(raw / b) with this b, for the judge loss and the feasibility loss (0: "
                 "unbounded, the paper)");
  return table;
}

const ConfigTable<GoalGanConfig>& GoalGanKeys() {
  using C = GoalGanConfig;
  static const ConfigTable<C> table =
      ConfigTable<C>("the Goal GAN's nets (common/models/setter_models_keys.cc)")
          .Field("goal_gan.generator_hidden", &C::generator_hidden, InRange("[1,65536]"),
                 "Goal GAN generator MLP hidden widths (paper appendix D: 3 x 64 location finding, 3 x 128 colour finding)")
          .Field("goal_gan.discriminator_hidden", &C::discriminator_hidden, InRange("[1,65536]"),
                 "Goal GAN discriminator MLP hidden widths (paper appendix D: 3 x 128)");
  return table;
}

const ConfigTable<GoalGanLabelOptions>& GoalGanLabelKeys() {
  using O = GoalGanLabelOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the Goal GAN's goal labels (common/models/setter_models_keys.cc)")
          .Field("goal_gan.attempts", &O::attempts, InRange("[1,1000]"),
                 "episodes each Goal GAN goal is attempted (by one actor, in a row), whose success rate labels it "
                 "(paper appendix D gives none; Florensa et al.'s code: 3)")
          .Field("goal_gan.r_min", &O::r_min, InRange("[0,1]"),
                 "a Goal GAN goal is intermediate (label 1) iff r_min < its success rate < r_max (Florensa et al.: 0.1)")
          .Field("goal_gan.r_max", &O::r_max, InRange("[0,1]"),
                 "upper bound of the intermediate success rates, strict (Florensa et al.: 0.9)");
  return table;
}

namespace {
const ConfigRegistrar kJudgeKeys(JudgeKeys());
const ConfigRegistrar kGoalGanLabelKeys(GoalGanLabelKeys());
const ConfigRegistrar kGoalGanKeys(GoalGanKeys());
}  // namespace

}  // namespace ssc::models
