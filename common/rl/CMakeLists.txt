# Targets of common/rl are added by the issue that builds it.
