# Targets of env are added by the issue that builds it.
