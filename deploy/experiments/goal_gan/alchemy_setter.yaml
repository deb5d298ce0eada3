# Condition "setter" of the goal_gan study, alchemy: the setter with the paper's three losses,
# conditioned on the first observation (deploy/experiments/alchemy.yaml).
extends: ../alchemy.yaml
experiment:
  name: goal_gan_alchemy_setter
actor:
  goal_source: setter
