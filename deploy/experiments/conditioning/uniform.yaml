# Condition "uniform" of the conditioning study: the same solver on goals uniform over the goal box [0,1]^4 (random goals).
extends: ../alchemy.yaml
experiment:
  name: conditioning_uniform
actor:
  goal_source: uniform
