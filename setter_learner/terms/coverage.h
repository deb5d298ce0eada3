// Coverage (paper section 3.3): log p(S(z, f) | f), the mean log-density of the step's own
// goals; minimising it raises the setter's entropy so it proposes every goal it can.
#pragma once

#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct CoverageOptions : TermOptionsOf<CoverageOptions> {
  static constexpr char kName[] = "coverage";  // keys: setter.loss_coverage, setter.coverage_weight
};

}  // namespace ssc::setter
