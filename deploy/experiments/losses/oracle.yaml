# Condition "oracle" of the losses study: the same solver on the env's valid goals (the reference,
# run twice on every seed: the noise floor).
extends: ../alchemy.yaml
experiment:
  name: losses_oracle
actor:
  goal_source: oracle
