# Smoke test of the whole solver loop: the 1D corridor env, a tiny net, oracle goals.
# deploy/run_local.sh deploy/experiments/trivial_smoke.yaml --actors 2
experiment:
  name: trivial_smoke
  seed: 1
transport:
  domain_id: 17
  lease_s: 3
env:
  name: trivial
  params:
    size: 7        # random play succeeds ~52% of the time, a trained solver ~100%
    max_steps: 8
solver:
  channels: [4]
  blocks: 0
  torso: 16
  goal_embed: 8
  lstm: 16
  policy_hidden: 16
  value_hidden: 16
actor:
  num_envs: 8
  unroll_length: 10
  goal_source: oracle
  eval_envs: 2
learner:
  batch_size: 8
  learning_rate: 0.002
  entropy_cost: 0.01
  max_updates: 400
  checkpoint_interval_s: 30
metrics:
  report_interval_s: 2
