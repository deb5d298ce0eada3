#include "setter_learner/terms/coverage.h"

namespace ssc::setter {

Result<CoverageOptions> CoverageOptions::FromConfig(const Config& config) {
  CoverageOptions o;
  o.on = config.Bool("setter.loss_coverage");
  SSC_ASSIGN_OR_RETURN(o.weight, NonNegativeFloat(config, "setter.coverage_weight"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

namespace {

class Coverage final : public SetterTerm {
 public:
  Coverage(const CoverageOptions&, TermSetup&) {}
  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override { return ctx.mean_log_prob; }
};

const SetterTermRegistrar<CoverageOptions, Coverage> kRegistrar;

}  // namespace
}  // namespace ssc::setter
