// solver.*: the sizes of SolverNetConfig (solver_net.h); the paper's values (appendix A) are
// the struct's defaults.
#include "common/base/config_table.h"
#include "common/models/solver_net.h"

namespace ssc::models {

const ConfigTable<SolverNetConfig>& SolverNetKeys() {
  using C = SolverNetConfig;
  static const ConfigTable<C> table =
      ConfigTable<C>("the solver network (common/models/solver_net_keys.cc)")
          .Field("solver.channels", &C::channels, InRange("[1,1024]"), "ResNet section channels")
          .Field("solver.blocks", &C::blocks, InRange("[0,64]"), "residual blocks per ResNet section")
          .Field("solver.torso", &C::torso, InRange("[1,65536]"), "linear layer after the ResNet")
          .Field("solver.goal_embed", &C::goal_embed, InRange("[1,65536]"), "linear goal embedding width")
          .Field("solver.lstm", &C::lstm, InRange("[1,65536]"), "LSTM hidden units")
          .Field("solver.policy_hidden", &C::policy_hidden, InRange("[1,65536]"), "policy MLP hidden units")
          .Field("solver.value_hidden", &C::value_hidden, InRange("[1,65536]"), "value MLP hidden units");
  return table;
}

namespace {
const ConfigRegistrar kSolverNetKeys(SolverNetKeys());
}  // namespace

}  // namespace ssc::models
