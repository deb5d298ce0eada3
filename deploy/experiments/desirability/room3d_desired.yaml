# Condition "desired" of the desirability study's 3D group: the solver trained on the desired
# distribution itself (pairs of the 12 bright colours; the paper finds no learning from it).
extends: ../room3d.yaml
experiment:
  name: desirability_room3d_desired
actor:
  goal_source: desired
