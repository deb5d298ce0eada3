# Condition "untargeted" of the desirability study: the setter on alchemy with its three losses
# and no desirability loss (the setter of the losses study's V+F+C).
extends: ../alchemy.yaml
experiment:
  name: desirability_untargeted
actor:
  goal_source: setter
setter:
  loss_desirability: false
