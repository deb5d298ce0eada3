# Condition "fc" of the losses study's 3D groups (RESULTS.md beside this file, paper fig. 3b-c):
# the setter on the 3D room with the losses F+C only (V validity, F feasibility, C coverage;
# section 3.3). The group's set picks single colours or colour pairs.
extends: ../room3d.yaml
experiment:
  name: losses_room3d_fc
actor:
  goal_source: setter
setter:
  loss_validity: false
  loss_feasibility: true
  loss_coverage: true
