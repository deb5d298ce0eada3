# Condition "oracle" of the location-finding curriculum (RESULTS.md beside this file): the
# solver of paper.yaml and remedy.yaml trained on the env's valid goals (uniform over the
# L-shaped room, which is also the eval distribution): the reference every curriculum is paired
# with, seed by seed. A small net that learns visibly within a few minutes on 2 cores.
#   deploy/run_local.sh deploy/experiments/location/oracle.yaml
# The solver was tuned on oracle goals with tests/bench/learning/run_learning_bench.py (seed 1,
# eval success on 500 episodes, batch 8 and entropy cost 0.005 then):
#   batch 16, lr 1e-3, RMSProp eps 1e-2:  first >= 0.95 at 768k steps (0.83 at 1M)
#   batch 8 (2x the updates per env step): 704k
#   batch 8, unroll 10:                    704k, slower in wall time, collapsed to 0.08 at 960k
#   batch 8, lr 6e-4, eps 1e-5:            384k (seed 2: 448k), but transient collapses late
#                                          (seed 2: 0.11 at 896k, seed 1: 0.75 at 896k)
#   + lr annealed to 0 over 1M, publish every 2 updates: 384k / 448k (seeds 1 / 2), then
#                                          >= 0.978 at every checkpoint, 1.0 at 1M
# eps = 1e-2 sits inside the square root (TF convention) and dominated the RMS of these small
# nets' gradients (~0.04), making RMSProp plain SGD; 1e-5 restores per-parameter step sizes.
# Batch 16 and entropy cost 0.01 came from the curriculum bench (the comments below), so that
# every condition trains the same learner.
experiment:
  name: location_oracle
  seed: 1
transport:
  domain_id: 18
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
  goal_source: oracle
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
