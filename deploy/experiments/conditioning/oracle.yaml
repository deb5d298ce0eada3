# Condition "oracle" of the conditioning study: the same solver on the env's valid goals (run twice on every seed: the noise floor).
extends: ../alchemy.yaml
experiment:
  name: conditioning_oracle
actor:
  goal_source: oracle
