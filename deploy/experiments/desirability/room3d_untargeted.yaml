# Condition "untargeted" of the desirability study's 3D group: the setter on the 3D colour pairs
# with its three losses and no desirability loss.
extends: ../room3d.yaml
experiment:
  name: desirability_room3d_untargeted
actor:
  goal_source: setter
setter:
  loss_desirability: false
