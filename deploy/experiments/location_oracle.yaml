# The solver alone on 2D location finding (L-shaped room) with oracle goals: a small net that
# learns visibly within a few minutes on 2 cores (1M env steps, ~2 min with 2 actors).
# Tuned with tests/bench/learning/run_learning_bench.py (seed 1, eval success on 500 episodes):
#   batch 16, lr 1e-3, RMSProp eps 1e-2:  first >= 0.95 at 768k steps (0.83 at 1M)
#   batch 8 (2x the updates per env step): 704k
#   batch 8, unroll 10:                    704k, slower in wall time, collapsed to 0.08 at 960k
#   batch 8, lr 6e-4, eps 1e-5:            384k (seed 2: 448k), but transient collapses late
#                                          (seed 2: 0.11 at 896k, seed 1: 0.75 at 896k)
#   + lr annealed to 0 over 1M, publish every 2 updates: 384k / 448k (seeds 1 / 2), then
#                                          >= 0.978 at every checkpoint, 1.0 at 1M  <- this file
# eps = 1e-2 sits inside the square root (TF convention) and dominated the RMS of these small
# nets' gradients (~0.04), making RMSProp plain SGD; 1e-5 restores per-parameter step sizes.
#   deploy/run_local.sh deploy/experiments/location_oracle.yaml --actors 2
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
  batch_size: 8
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  entropy_cost: 0.005
  lr_anneal_updates: 6250  # linearly to 0 at 1M env steps: late transient collapses otherwise
  publish_every: 2
  max_updates: 6250  # 1M env steps (unroll 20 x batch 8 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
