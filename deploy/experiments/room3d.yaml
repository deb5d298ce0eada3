# The 3D room (paper section 4, appendix B.3) as every 3D study runs it: the small single-colour
# config deploy/experiments/room3d/oracle_small.yaml (24x32 render, the location solver, 150-step
# episodes, its measured learning in room3d/RESULTS.md), with the paper's 3D setter. The
# condition configs of deploy/experiments/{losses,conditioning,desirability}/room3d_*.yaml extend
# this file and change only their goal source or setter terms; a study group's `set` picks the
# task (colour_pair, recoloured).
#
# Alone it is the oracle condition:
#   deploy/run_local.sh runs/study-losses/configs/room3d-oracle.yaml   (composed by reproduce.sh)
extends: room3d/oracle_small.yaml
study:  # read by deploy/reproduce.sh, removed before a process sees the config
  # Env steps a run: half oracle_small.yaml's budget, whose solver's eval success is flat from 2M
  # on (room3d/RESULTS.md); every condition anneals its learning rate to 0 at this budget.
  frames: 3000000
  frames_per_minute: 150000  # an estimate (the solver alone does 420k-600k/min); not yet measured with the setter learner
experiment:
  name: room3d_oracle
  seed: 1
transport:
  domain_id: 42
actor:
  goal_source: oracle
# The paper's 3D setter (appendix A): 3 highway blocks of hidden 32 for the colour tasks (128 for
# the recoloured room: the conditioning group sets it), Adam 2e-4; vision features into the
# setter scaled by 0.1 and into the judge by 1e-6 (recoloured room, observation-conditioned).
setter:
  hidden: 32
  learning_rate: 0.0002
  feature_scale: 0.1
  conditioning: none
  loss_validity: true
  loss_feasibility: true
  loss_coverage: true
  loss_desirability: false
  desirability_weight: 5  # paper: beta_des 5 on the 3D colour pairs, when desirability is on
  checkpoint_interval_s: 60
judge:
  feature_scale: 0.000001
