# Condition "oracle" of the conditioning study's 3D group: the env's oracle goals in the
# recoloured room (pillow tops and whole faces in view; run twice on every seed: the noise floor).
extends: ../room3d.yaml
experiment:
  name: conditioning_room3d_oracle
actor:
  goal_source: oracle
