// Desirability (paper section 3.3): beta * E[D(S(z, f))], D the Wasserstein critic the trainer
// steps (and clips) before the setter against the episodes' desired-goal samples. Minimising
// it moves the setter toward low D, which the critic assigns to desired goals.
#pragma once

#include <vector>

#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct DesirabilityOptions : TermOptionsOf<DesirabilityOptions> {
  static constexpr char kName[] = "desirability";
  DesirabilityOptions() { on = false; }  // weight = beta_des
  std::vector<int> critic_hidden = {64, 64, 64};  // setter.critic_hidden
  float critic_clip = 0.1f;                        // setter.critic_clip

  // Keys: setter.loss_desirability (on), setter.desirability_weight and the two above.
  Status Validate() const override;  // at least one critic layer
};

}  // namespace ssc::setter
