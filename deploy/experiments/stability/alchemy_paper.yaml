# Condition "paper" of the stability study, alchemy: the setter with the paper's losses
# (deploy/experiments/alchemy.yaml), at the alchemy budget.
extends: ../alchemy.yaml
experiment:
  name: stability_alchemy_paper
actor:
  goal_source: setter
