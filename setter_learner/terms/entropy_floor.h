// The entropy floor (the adopted remedy against the setter's collapse after mastery): the
// squared hinge max(0, H_min - H)^2 on the step's entropy estimate H = -mean log p(S(z, f) | f),
// H_min the uniform law's entropy on the goal box minus `gap` nats. Zero above the floor, so
// it leaves the paper's losses alone until the setter's mass folds onto a few goals.
#pragma once

#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct EntropyFloorOptions : TermOptionsOf<EntropyFloorOptions> {
  static constexpr char kName[] = "entropy_floor";
  EntropyFloorOptions() { on = false, weight = 0.f; }
  float gap = 1.f;  // setter.entropy_floor_gap: nats below the uniform entropy of the box
  // Keys: setter.entropy_floor_weight (a config turns the term on when it is > 0) and the one above.
};

}  // namespace ssc::setter
