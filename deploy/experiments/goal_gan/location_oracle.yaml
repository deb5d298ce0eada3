# Condition "oracle" of the goal_gan study, location finding (run twice on every seed: the noise floor).
extends: ../location/oracle.yaml
experiment:
  name: goal_gan_location_oracle
