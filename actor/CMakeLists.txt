# Targets of actor are added by the issue that builds it.
