# Targets of idl are added by the issue that builds it.
