// The solver learner's training-step keys: learner.* of TrainerOptions (trainer.h), whose member
// initializers are the defaults (IMPALA's, Espeholt et al. 2018).
#include "common/base/config_table.h"
#include "solver_learner/trainer.h"

namespace ssc::solver {

const ConfigTable<TrainerOptions>& TrainerKeys() {
  using O = TrainerOptions;
  using L = ImpalaLossOptions;
  using R = nn::RmsPropOptions;
  using V = rl::VTraceClip;
  static const ConfigTable<O> table =
      ConfigTable<O>("the solver's training step (solver_learner/trainer_keys.cc)")
          .Field("learner.learning_rate", Member(&O::rmsprop, &R::learning_rate), InRange("[0,inf)"),
                 "RMSProp learning rate")
          .Field("learner.lr_anneal_updates", &O::lr_anneal_updates, InRange("[0,inf]"),
                 "anneal the learning rate linearly to 0 over this many updates, then hold 0 (IMPALA's schedule; "
                 "0: constant)")
          .Field("learner.rmsprop_decay", Member(&O::rmsprop, &R::decay), InRange("[0,1)"), "RMSProp decay")
          .Field("learner.rmsprop_epsilon", Member(&O::rmsprop, &R::epsilon), InRange("(0,inf)"), "RMSProp epsilon")
          .Field("learner.grad_clip", &O::grad_clip, InRange("[0,inf)"), "global gradient-norm clip (0: off)")
          .Field("learner.discount", Member(&O::loss, &L::discount), InRange("[0,1]"), "discount gamma")
          .Field("learner.baseline_cost", Member(&O::loss, &L::baseline_cost), InRange("[0,inf)"),
                 "value loss weight")
          .Field("learner.entropy_cost", Member(&O::loss, &L::entropy_cost), InRange("[0,inf)"),
                 "entropy regulariser weight")
          .Field("learner.rho_bar", Member(&O::loss, &L::clip, &V::rho_bar), InRange("(0,inf)"), "V-trace rho clip")
          .Field("learner.c_bar", Member(&O::loss, &L::clip, &V::c_bar), InRange("(0,inf)"), "V-trace c clip")
          .Field("learner.pg_rho_bar", Member(&O::loss, &L::clip, &V::pg_rho_bar), InRange("(0,inf)"),
                 "policy-gradient rho clip")
          .Field("learner.bootstrap_time_limit", Member(&O::loss, &L::bootstrap_time_limit),
                 "an episode cut by its step limit: false treats the cut as terminal with reward 0, as the paper's "
                 "environments define it (appendix B: \"the episode would terminate with a reward of 0 after 500 "
                 "environment steps\") and as IMPALA does; true bootstraps the target with gamma V(x_t) of the cut "
                 "episode's last observation (partial-episode bootstrapping); measured on the trivial corridor "
                 "integration test (8-step limit): eval 0.52-0.61 after 400 updates with it on against >= 0.9 off");
  return table;
}

namespace {
const ConfigRegistrar kTrainerKeys(TrainerKeys());
}  // namespace

}  // namespace ssc::solver
