# Condition "paper" of the stability study, location finding: the setter with the paper's losses
# exactly (deploy/experiments/location/paper.yaml), run to 3M env steps.
extends: ../location/paper.yaml
experiment:
  name: stability_location_paper
