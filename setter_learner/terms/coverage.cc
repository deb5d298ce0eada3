#include "setter_learner/terms/coverage.h"

namespace ssc::setter {

namespace {

const ConfigTable<CoverageOptions>& CoverageKeys() {
  using O = CoverageOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's coverage loss (setter_learner/terms/coverage.cc)")
          .Field("setter.loss_coverage", &O::on, "coverage loss log p(S(z,f) | f) on")
          .Field("setter.coverage_weight", &O::weight, InRange("[0,inf)"), "weight of the coverage loss in the setter loss");
  return table;
}

class Coverage final : public SetterTerm {
 public:
  Coverage(const CoverageOptions&, TermSetup&) {}
  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override { return ctx.mean_log_prob; }
};

const SetterTermRegistrar<CoverageOptions, Coverage> kRegistrar(CoverageKeys());

}  // namespace
}  // namespace ssc::setter
