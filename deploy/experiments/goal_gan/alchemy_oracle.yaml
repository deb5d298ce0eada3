# Condition "oracle" of the goal_gan study, alchemy (run twice on every seed: the noise floor).
extends: ../alchemy.yaml
experiment:
  name: goal_gan_alchemy_oracle
actor:
  goal_source: oracle
