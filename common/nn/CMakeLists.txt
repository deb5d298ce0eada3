# Targets of common/nn are added by the issue that builds it.
