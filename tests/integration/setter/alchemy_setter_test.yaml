# The setter system on a small alchemy (paper appendix B.2) for the integration tests: 2
# objects, a short step limit, the tiny solver of trivial_smoke.yaml and a small setter and
# judge conditioned on the 4x4x3 resize of the first observation (setter.conditioning resize4),
# so the conditioning path goes over DDS into both. experiment.name, transport.domain_id and
# experiment.run_root are set per test case.
experiment:
  name: setter_it
  seed: 1
transport:
  domain_id: 120
  lease_s: 2
env:
  name: alchemy
  params:
    objects: 2
    epsilon: 0.25  # a loose match, so that some setter goals succeed and the judge sees both outcomes
    max_steps: 12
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
  goal_source: setter
  eval_envs: 2
learner:
  batch_size: 8
  learning_rate: 0.002
  entropy_cost: 0.01
  max_updates: 0
  checkpoint_interval_s: 30
setter:
  conditioning: resize4
  blocks: 2
  hidden: 16
  highway_layers: 1
  batch_size: 16
  replay_capacity: 2000
  replay_ratio: 2
  learning_rate: 0.001
  publish_every: 2
  max_updates: 0
  checkpoint_interval_s: 1
judge:
  hidden: 16
  layers: 2
metrics:
  report_interval_s: 1
