# Targets of common/dds are added by the issue that builds it.
