# Condition "resnet" of the conditioning study (RESULTS.md beside this file, paper fig. 4b): the
# setter on alchemy with setter.conditioning=resnet. Alchemy draws new object colours every
# episode (every Reset), so which goals are feasible changes from one episode to the next: only a
# setter that sees the episode can know them.
extends: ../alchemy.yaml
experiment:
  name: conditioning_resnet
actor:
  goal_source: setter
setter:
  conditioning: resnet
