# Condition "oracle" of the stability study, location finding (run twice on every seed: the noise floor).
extends: ../location/oracle.yaml
experiment:
  name: stability_location_oracle
