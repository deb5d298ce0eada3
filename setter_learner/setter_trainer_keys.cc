// The setter learner's training keys: setter.* of SetterOptions (setter_trainer.h), whose member
// initializers are the defaults (paper appendix A). Each loss term's keys are in its own file
// (terms/), the nets' beside their configs (common/models/setter_net_keys.cc,
// setter_models_keys.cc).
#include "common/base/config_table.h"
#include "setter_learner/setter_trainer.h"

namespace ssc::setter {

const ConfigTable<SetterOptions>& SetterKeys() {
  using O = SetterOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's training step (setter_learner/setter_trainer_keys.cc)")
          .Field("setter.learning_rate", Member(&O::adam, &nn::AdamOptions::learning_rate), InRange("(0,inf)"),
                 "Adam learning rate of setter, judge, critic and conditioning net (paper: 3e-4 alchemy, 2e-4 3D)")
          .Field("setter.batch_size", &O::batch_size, InRange("[1,65536]"), "episode results per setter/judge step")
          .Field("setter.replay_capacity", &O::replay_capacity, InRange("[1,100000000]"),
                 "most recent episode results kept for setter/judge steps (sampled uniformly)")
          .Field("setter.replay_ratio", &O::replay_ratio, InRange("(0,inf)"),
                 "setter/judge steps per setter.batch_size newly received episode results");
  return table;
}

namespace {
const ConfigRegistrar kSetterKeys(SetterKeys());
}  // namespace

}  // namespace ssc::setter
