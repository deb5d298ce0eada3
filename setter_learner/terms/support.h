// The support barrier (the adopted remedy): a penalty on setter goals outside the region the
// solver has been. The paper's validity, -log p(g_achieved | f), asks the setter to cover the
// achieved goals but costs little for mass elsewhere, so feasibility is free to meet a low f
// with goals the solver could never reach. The term keeps the last `memory` achieved goals of
// its batches (successes and failures: the solver was there either way); each setter sample g
// pays relu(d(g)^2 / r^2 - 1), d its distance to the nearest remembered goal with every
// coordinate in units of its range and r = `radius`. Inside that region the term is 0, so
// where feasibility can be met inside (a frontier the solver has not mastered) the setter
// meets it there; where it cannot (a mastered region), feasibility still wins at a weight well
// below its own.
//
// Conditioned setters: the region depends on the episode (an alchemy layout's objects are not
// another layout's), so each remembered goal carries its episode's conditioning features (what
// setter and judge see: the resize4 floats, or the ResNet's output when it was remembered) and
// the nearest goal is chosen in the joint distance |u - a_j|^2 + mean_k (c_k - c_jk)^2, u the
// sample in units of the range, c its episode's features: an achieved goal of a similar
// episode counts, one of a different episode does not. The penalty is on |u - a_j| alone, so
// inside r of the chosen goal the sample is free. Without conditioning this is the plain
// nearest goal. Cost: every sample against every remembered goal, (goal_dim + features)
// multiply-adds each.
// Stats: "support_outside", the share of this step's samples beyond r of their nearest goal
// (absent before any achieved goal).
#pragma once

#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct SupportOptions : TermOptionsOf<SupportOptions> {
  static constexpr char kName[] = "support";
  SupportOptions() { on = false, weight = 0.f; }
  float radius = 0.05f;  // setter.support_radius (units of the goal box's range)
  int memory = 4096;     // setter.support_memory (achieved goals remembered)
  // Keys: setter.support_weight (a config turns the term on when it is > 0) and the two above.
};

}  // namespace ssc::setter
