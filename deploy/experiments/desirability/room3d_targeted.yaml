# Condition "targeted" of the desirability study's 3D group (RESULTS.md beside this file, paper
# fig. 5a): the setter on the 3D colour pairs with the desirability loss on (a Wasserstein critic
# between the setter's goals and the desired pairs of the 12 bright colours, weight 5 as the
# paper's; section 3.3).
extends: ../room3d.yaml
experiment:
  name: desirability_room3d_targeted
actor:
  goal_source: setter
setter:
  loss_desirability: true
  desirability_weight: 5
