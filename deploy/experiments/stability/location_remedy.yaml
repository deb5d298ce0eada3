# Condition "remedy" of the stability study, location finding: the adopted remedy
# (deploy/experiments/location/remedy.yaml), run to 3M env steps.
extends: ../location/remedy.yaml
experiment:
  name: stability_location_remedy
