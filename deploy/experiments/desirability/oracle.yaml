# Condition "oracle" of the desirability study: the env's valid goals (run twice on every seed:
# the noise floor).
extends: ../alchemy.yaml
experiment:
  name: desirability_oracle
actor:
  goal_source: oracle
