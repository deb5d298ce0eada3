# Targets of common/models are added by the issue that builds it.
