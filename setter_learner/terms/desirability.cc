#include "setter_learner/terms/desirability.h"

namespace ssc::setter {

Status DesirabilityOptions::Validate() const {
  if (critic_hidden.empty()) return InvalidArgument("setter.critic_hidden is empty");
  return Status::Ok();
}

namespace {

const ConfigTable<DesirabilityOptions>& DesirabilityKeys() {
  using O = DesirabilityOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's desirability loss (setter_learner/terms/desirability.cc)")
          .Field("setter.loss_desirability", &O::on,
                 "desirability on: a Wasserstein critic against the episodes' desired-goal samples, setter loss beta * "
                 "E[D(S(z,f))]")
          .Field("setter.desirability_weight", &O::weight, InRange("[0,inf)"),
                 "desirability weight beta (paper: 5 colour pairs, 1.5 alchemy)")
          .Field("setter.critic_hidden", &O::critic_hidden, InRange("[1,65536]"), "desirability critic MLP hidden widths")
          .Field("setter.critic_clip", &O::critic_clip, InRange("(0,inf)"),
                 "critic parameters are clipped to [-c, c] before each setter step (Lipschitz)");
  return table;
}

class Desirability final : public SetterTerm {
 public:
  Desirability(const DesirabilityOptions&, TermSetup&) {}
  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override {
    SSC_CHECK_MSG(ctx.critic != nullptr, "desirability term without a critic");
    return nn::Mean(ctx.critic->Score(ctx.graph, ctx.goals));
  }
};

const SetterTermRegistrar<DesirabilityOptions, Desirability> kRegistrar(DesirabilityKeys());

}  // namespace
}  // namespace ssc::setter
