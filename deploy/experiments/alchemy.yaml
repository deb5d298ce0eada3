# Alchemy (paper appendix B.2) as every alchemy study runs it: the one place its sizing lives.
# The condition configs of deploy/experiments/{losses,conditioning,desirability,goal_gan,stability}/
# extend this file (`extends:`, resolved by deploy/reproduce.sh) and change only their goal source
# or setter terms, so a change here moves every alchemy condition at once.
#
# The setter's and judge's settings are the paper's for alchemy: setter highway width 512,
# features scaled by 0.1 into the setter and 1e-7 into the judge, Adam 3e-4; setter and judge see
# the first observation through the shared ResNet (the objects' colours change every episode, so
# what is feasible does too). The env size, the solver and the budget below are provisional: they
# are the location-finding solver on the smallest alchemy that visibly learns on 2 cores (2
# objects, epsilon 0.25, 30 steps: oracle success 0.15 -> 0.33 in 800k env steps), until the
# alchemy sizing (objects, epsilon, episode length, budget at most 1 hour a run) is measured.
# At hidden 512 the setter and judge hold 31M parameters: ~0.1 setter steps/s measured on this
# 2-core machine while it was shared (load average 8), a cost the sizing has to weigh.
#
# Alone it is the oracle condition (goals from the env's valid combinations); by hand:
#   deploy/run_local.sh runs/study-losses/configs/alchemy-oracle.yaml   (composed by reproduce.sh)
study:  # read by deploy/reproduce.sh, removed before a process sees the config
  frames: 3000000            # env steps a run (the same for every condition of a study)
  frames_per_minute: 100000  # this budget's rate on 2 cores: --budget-minutes M runs M x this
experiment:
  name: alchemy_oracle
  seed: 1
transport:
  domain_id: 22
  lease_s: 3
env:
  name: alchemy
  params:
    objects: 2
    epsilon: 0.25
    max_steps: 30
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
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  entropy_cost: 0.01
  lr_anneal_updates: 9375  # linearly to 0 at the budget (reproduce.sh sets it to each run's)
  publish_every: 2
  max_updates: 9375  # 3M env steps (unroll 20 x batch 16 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
setter:
  conditioning: resnet
  feature_scale: 0.1
  hidden: 512
  learning_rate: 0.0003
  batch_size: 64
  replay_capacity: 10000
  replay_ratio: 1
  publish_every: 5
  checkpoint_interval_s: 60
  # The paper's losses (section 3.3): validity, feasibility, coverage; desirability only where a
  # study targets the desired distribution.
  loss_validity: true
  loss_feasibility: true
  loss_coverage: true
  loss_desirability: false
  desirability_weight: 1.5  # paper: 1.5 on alchemy, when desirability is on
judge:
  feature_scale: 0.0000001
