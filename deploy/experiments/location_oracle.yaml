# The solver alone on 2D location finding (L-shaped room) with oracle goals: a small net that
# learns visibly within a few minutes on 2 cores.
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
  eval_fraction: 0.1
learner:
  batch_size: 16
  learning_rate: 0.001
  entropy_cost: 0.005
  max_updates: 4000
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
