// Feasibility: the setter's goals for f should be ones the judge rates as solved with
// probability f. Gradients flow through the judge, which this term does not step.
//   kGoal (paper, section 3.3): every goal, (J(S(z,f)) - logit f)^2.
//   kBlend: (1 - a) goal form + a group form. The group form asks it of the average goal: the rows form groups
//          of `group` that share one f and one episode, each group's loss is
//          (logit(mean_i sigmoid J_i) - logit f)^2, so a setter can meet f with a mixture of
//          goals the solver always solves and goals it never does - the only way once it has
//          mastered every valid goal; with coverage, that mixture spreads over the whole valid
//          region instead of folding onto its edge. a rises from 0 to 1 as the judge's mean
//          predicted success on the batch's achieved goals, m, goes from `blend_from` to
//          `blend_to`: m is the judge's estimate of how much of where the solver goes it can
//          reach on demand, so the setter proposes goals of intermediate difficulty (the
//          paper's curriculum) while the solver is learning, and meets f on average once it
//          has mastered the region it explores. A batch without achieved goals keeps the last
//          a (checkpointed as trainer/feasibility_blend).
// Stats (blend): "achieved_feasibility" (m, when the batch has achieved goals), "feasibility_blend" (a).
#pragma once

#include "setter_learner/terms/term.h"

namespace ssc::setter {

enum class FeasibilityForm { kGoal, kBlend };

struct FeasibilityOptions : TermOptionsOf<FeasibilityOptions> {
  static constexpr char kName[] = "feasibility";
  FeasibilityForm form = FeasibilityForm::kGoal;  // setter.feasibility_form
  int group = 8;                                  // setter.feasibility_group
  float blend_from = 0.5f;                        // setter.feasibility_blend_from
  float blend_to = 0.8f;                          // setter.feasibility_blend_to

  // Keys: setter.loss_feasibility (on), setter.feasibility_weight and the four above.
  Status Validate() const override;  // blend_from < blend_to
};

}  // namespace ssc::setter
