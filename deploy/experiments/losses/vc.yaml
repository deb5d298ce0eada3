# Condition "vc" of the losses study (RESULTS.md beside this file, paper fig. 3a): the setter on
# alchemy with the losses V+C only (V validity, F feasibility, C coverage; section 3.3).
extends: ../alchemy.yaml
experiment:
  name: losses_vc
actor:
  goal_source: setter
setter:
  loss_validity: true
  loss_feasibility: false
  loss_coverage: true
