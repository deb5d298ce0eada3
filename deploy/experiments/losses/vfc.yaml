# Condition "vfc" of the losses study (RESULTS.md beside this file, paper fig. 3a): the setter on
# alchemy with the losses V+F+C only (V validity, F feasibility, C coverage; section 3.3).
extends: ../alchemy.yaml
experiment:
  name: losses_vfc
actor:
  goal_source: setter
setter:
  loss_validity: true
  loss_feasibility: true
  loss_coverage: true
