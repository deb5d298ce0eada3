# Condition "paper" of the location-finding curriculum (RESULTS.md beside this file): the
# setter-solver curriculum on 2D location finding (paper appendix A, the supplementary figure
# on the curriculum heat map) with the paper's losses exactly (section 3.3). The L-shaped room
# fills the bottom-left of a 16x16 goal box; the setter (RealNVP, unconditioned: the room is
# the same every episode) learns where the room is (validity), how hard each goal is for the
# solver through the judge (feasibility), and to spread out (coverage). Past mastery these
# losses fold the setter's mass onto the room's edge (RESULTS.md); remedy.yaml is the measured
# remedy, oracle.yaml and uniform.yaml the same solver on other goal sources.
#   deploy/run_local.sh deploy/experiments/location/paper.yaml
experiment:
  name: location_paper
  seed: 1
transport:
  domain_id: 19
  lease_s: 3
env:
  name: location2d
  params:
    size: 16
    room: 10
    cell_px: 1
    max_steps: 50
solver:
  channels: [8, 16]
  blocks: 1
  torso: 64
  goal_embed: 32
  lstm: 64
  policy_hidden: 32
  value_hidden: 32
actor:
  num_envs: 16
  unroll_length: 20
  goal_source: setter
  eval_envs: 2  # + 2 envs on the eval distribution, never trained on
learner:
  # 16, not 8: the blend remedy (without its coverage weight) first reached eval 0.95 at 0.6M / 0.8M / 1.0M (seeds 1, 3, 4)
  # against 1.2M / 1.0M / 1.4M at 8; the oracle and the paper's losses move by a checkpoint
  # either way (curriculum bench, 3M env steps, 200k checkpoints).
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  # 0.01, not 0.005: with checkpoints every 16k steps the oracle's solver at 0.005 oscillates
  # between ~1.0 and below 0.2 while it learns (6 and 11 checkpoints below 0.8 after first
  # reaching 0.9, seeds 1 and 2); at 0.01, 3 and 1, and it reaches 0.95 no later.
  entropy_cost: 0.01
  lr_anneal_updates: 3125  # linearly to 0 at 1M env steps: late transient collapses otherwise
  publish_every: 2
  max_updates: 3125  # 1M env steps (unroll 20 x batch 16 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
setter:
  hidden: 32
  batch_size: 64
  replay_capacity: 5000
  replay_ratio: 1
  learning_rate: 0.0003
  publish_every: 5
  density_every_updates: 100  # ~5 snapshots over this job's ~500 setter steps: the heat map's columns
  checkpoint_interval_s: 60
