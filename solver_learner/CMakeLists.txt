# Targets of solver_learner are added by the issue that builds it.
