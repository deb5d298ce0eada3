#include "setter_learner/terms/desirability.h"

namespace ssc::setter {

Result<DesirabilityOptions> DesirabilityOptions::FromConfig(const Config& config) {
  DesirabilityOptions o;
  o.on = config.Bool("setter.loss_desirability");
  SSC_ASSIGN_OR_RETURN(o.weight, NonNegativeFloat(config, "setter.desirability_weight"));
  o.critic_hidden.clear();
  for (int64_t h : config.IntList("setter.critic_hidden")) o.critic_hidden.push_back(static_cast<int>(h));
  o.critic_clip = static_cast<float>(config.Float("setter.critic_clip"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status DesirabilityOptions::Validate() const {
  SSC_RETURN_IF_ERROR(TermOptions::Validate());
  if (critic_hidden.empty()) return InvalidArgument("setter.critic_hidden is empty");
  for (int h : critic_hidden)
    if (h < 1) return InvalidArgument("setter.critic_hidden widths must be >= 1, got " + std::to_string(h));
  if (!(critic_clip > 0.f)) return InvalidArgument("setter.critic_clip must be > 0");
  return Status::Ok();
}

namespace {

class Desirability final : public SetterTerm {
 public:
  Desirability(const DesirabilityOptions&, TermSetup&) {}
  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override {
    SSC_CHECK_MSG(ctx.critic != nullptr, "desirability term without a critic");
    return nn::Mean(ctx.critic->Score(ctx.graph, ctx.goals));
  }
};

const SetterTermRegistrar<DesirabilityOptions, Desirability> kRegistrar;

}  // namespace
}  // namespace ssc::setter
