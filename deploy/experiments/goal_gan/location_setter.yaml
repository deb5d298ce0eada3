# Condition "setter" of the goal_gan study, location finding: the main job's setter (the paper's
# losses with the adopted remedy), as deploy/experiments/location/remedy.yaml runs it.
extends: ../location/remedy.yaml
experiment:
  name: goal_gan_location_setter
