# Condition "oracle" of the losses study's 3D groups: the same solver on the env's oracle goals
# (room3d/oracle_small.yaml's: pillow tops and whole faces in view; run twice on every seed: the
# noise floor).
extends: ../room3d.yaml
experiment:
  name: losses_room3d_oracle
actor:
  goal_source: oracle
