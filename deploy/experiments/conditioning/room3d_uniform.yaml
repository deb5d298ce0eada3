# Condition "uniform" of the conditioning study's 3D group: the same solver on goals uniform over
# the colour cube [0,1]^3 (random goals).
extends: ../room3d.yaml
experiment:
  name: conditioning_room3d_uniform
actor:
  goal_source: uniform
