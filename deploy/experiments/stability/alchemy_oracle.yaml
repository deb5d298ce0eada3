# Condition "oracle" of the stability study, alchemy (run twice on every seed: the noise floor).
extends: ../alchemy.yaml
experiment:
  name: stability_alchemy_oracle
actor:
  goal_source: oracle
