# Condition "none" of the conditioning study's 3D group (RESULTS.md beside this file, paper fig.
# 4a): the setter on the recoloured 3D room with setter.conditioning=none. Every Reset recolours
# walls, floor, ceiling and objects into two random colours, so which colours can be shown
# changes from one episode to the next: only a setter that sees the episode can know them.
extends: ../room3d.yaml
experiment:
  name: conditioning_room3d_none
actor:
  goal_source: setter
setter:
  conditioning: none
