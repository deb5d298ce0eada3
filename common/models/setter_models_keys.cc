// judge.*: the sizes and constants of JudgeConfig (setter_models.h), whose member initializers
// are the defaults (paper appendix A.1).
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

namespace {
const ConfigRegistrar kJudgeKeys(JudgeKeys());
}  // namespace

}  // namespace ssc::models
