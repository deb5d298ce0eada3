// Validity (paper section 3.3): -log p(g_achieved + xi | f) over the batch's achieved goals,
// xi ~ U(0, delta * range) per coordinate, each with its own f ~ U(0, 1): the setter learns
// to propose the goals the solver reaches, whatever goal it was given.
#pragma once

#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct ValidityOptions : TermOptionsOf<ValidityOptions> {
  static constexpr char kName[] = "validity";
  float noise = 0.02f;  // setter.validity_noise: delta as a fraction of each coordinate's range
  // Keys: setter.loss_validity (on), setter.validity_weight and the one above.
};

}  // namespace ssc::setter
