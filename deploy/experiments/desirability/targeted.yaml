# Condition "targeted" of the desirability study (RESULTS.md beside this file, paper fig. 5): the
# setter on alchemy with the desirability loss on (a Wasserstein critic between the setter's
# goals and the episode's desired goals, weight 1.5 as the paper's alchemy; section 3.3).
extends: ../alchemy.yaml
experiment:
  name: desirability_targeted
actor:
  goal_source: setter
setter:
  loss_desirability: true
  desirability_weight: 1.5
