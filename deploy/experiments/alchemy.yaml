# Alchemy (paper appendix B.2) as every alchemy study runs it. The condition configs of
# deploy/experiments/{losses,conditioning,desirability,goal_gan,stability}/ extend this file
# (`extends:`, resolved by deploy/reproduce.sh) and change only their goal source or setter terms.
# This file in turn extends deploy/experiments/alchemy/settings.yaml, the one place the alchemy
# sizing lives (env size, solver, learner values, the paper's setter and judge settings), measured
# in deploy/experiments/alchemy/RESULTS.md: a change there moves every alchemy condition at once.
# Here only what a study adds: its budget, the oracle as the default goal source, the setter's
# observation conditioning and its losses.
#
# At hidden 512 the setter and judge hold 31M parameters: ~0.1 setter steps/s measured on this
# 2-core machine while it was shared (load average 8), a cost the sizing has to weigh.
#
# Alone it is the oracle condition (goals from the env's valid combinations); by hand:
#   deploy/run_local.sh runs/study-losses/configs/alchemy-oracle.yaml   (composed by reproduce.sh)
extends: alchemy/settings.yaml
study:  # read by deploy/reproduce.sh, removed before a process sees the config
  frames: 1280000            # env steps a run: settings.yaml's budget (the same for every condition)
  frames_per_minute: 100000  # this budget's rate on 2 cores: --budget-minutes M runs M x this
experiment:
  name: alchemy_oracle
  seed: 1
transport:
  domain_id: 22
  lease_s: 3
actor:
  goal_source: oracle
learner:
  lr_anneal_updates: 4000  # linearly to 0 at the budget (reproduce.sh sets it to each run's)
setter:
  conditioning: resnet
  # The paper's losses (section 3.3): validity, feasibility, coverage; desirability only where a
  # study targets the desired distribution.
  loss_validity: true
  loss_feasibility: true
  loss_coverage: true
  loss_desirability: false
  desirability_weight: 1.5  # paper: 1.5 on alchemy, when desirability is on
