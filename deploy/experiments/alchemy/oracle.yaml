# Condition "oracle" of the alchemy studies: the solver trained on the env's valid goals (uniform
# over the subsets of this episode's objects that an expert collects within the step limit,
# combined by max): the reference every alchemy curriculum is paired with, seed by seed.
#   deploy/run_local.sh deploy/experiments/alchemy/oracle.yaml
# The blocks from env: on are settings.yaml's (copied: check_alchemy_configs.py keeps them equal).
experiment:
  name: alchemy_oracle
  seed: 1
transport:
  domain_id: 24
  lease_s: 3
env:
  name: alchemy
  params:
    # The paper's room has 4 objects; with 4 (epsilon 0.05, 100 steps) this solver stays at
    # chance (policy entropy ln 4, eval success 0.16, the random walk's) after 1.4M env steps.
    # 2 objects, a loose match and a short episode learn within the budget (RESULTS.md).
    objects: 2
    epsilon: 0.25
    max_steps: 30
solver:
  # The location solver (deploy/experiments/location/oracle.yaml); the paper's is ResNet
  # 16/32/32 x 2 blocks, LSTM 256, policy 64, value 128: ~10x the cost per env step.
  channels: [8, 16]
  blocks: 1
  torso: 64
  goal_embed: 32
  lstm: 64
  policy_hidden: 32
  value_hidden: 32
actor:
  num_envs: 16
  goal_source: oracle
  unroll_length: 20
  eval_envs: 2  # + 2 envs on the eval distribution, never trained on
learner:
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  # 0.001, not the location solver's 0.01: at 0.01 the policy stays at ln 4 = 1.386 nats and
  # eval success at the random walk's 0.14 for 520k env steps (RESULTS.md).
  entropy_cost: 0.001
  # 0.95, not 0.99: in a 30-step episode a step towards the right object is worth more at 0.95;
  # with 0.99 (entropy 0.001) the policy moved later (RESULTS.md).
  discount: 0.95
  publish_every: 2
  # 1.28M env steps (unroll 20 x batch 16 per update): the oracle took off between 350k and 700k
  # env steps (3 seeds, RESULTS.md); ~13 min for one run alone on this 2-core host.
  max_updates: 4000
  checkpoint_interval_s: 60
# The paper's alchemy setter (appendix A, training): highway hidden 512, Adam 3e-4; vision
# features into the setter scaled by 0.1 and into the judge by 1e-7 (observation-conditioned
# setter and judge).
setter:
  hidden: 512
  feature_scale: 0.1
  learning_rate: 0.0003
  batch_size: 64
  replay_capacity: 5000
  replay_ratio: 1
  publish_every: 5
  checkpoint_interval_s: 60
judge:
  feature_scale: 0.0000001
metrics:
  report_interval_s: 5
