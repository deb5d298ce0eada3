# Condition "desired" of the desirability study: the solver trained on the desired distribution
# itself (alchemy's hardest goals: a uniform subset of half the objects combined).
extends: ../alchemy.yaml
experiment:
  name: desirability_desired
actor:
  goal_source: desired
