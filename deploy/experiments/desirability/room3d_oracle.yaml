# Condition "oracle" of the desirability study's 3D group: the env's oracle goals on the colour
# pairs (run twice on every seed: the noise floor).
extends: ../room3d.yaml
experiment:
  name: desirability_room3d_oracle
actor:
  goal_source: oracle
