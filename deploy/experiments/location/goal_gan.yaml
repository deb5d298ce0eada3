# Condition "goal_gan" of the location-finding curriculum (RESULTS.md beside this file): the
# solver of oracle.yaml trained on the Goal GAN baseline's goals (paper appendix D, the
# asynchronous Goal GAN of Florensa et al. 2017): setter_learner trains an LSGAN generator and
# discriminator on goals labelled intermediate when 0.1 < success rate < 0.9 over their 3
# attempts, and each actor draws 1/3 of its goals from a memory of up to 10,000 goals (each
# generated goal kept with probability 0.01) and 2/3 from the newest generator. Every Goal GAN
# key it relies on is written out below, defaults included.
#   deploy/run_local.sh deploy/experiments/location/goal_gan.yaml
experiment:
  name: location_goal_gan
  seed: 1
transport:
  domain_id: 22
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
  goal_source: goal_gan
  eval_envs: 2  # + 2 envs on the eval distribution, never trained on
learner:
  # The solver and learner of oracle.yaml, uniform.yaml, paper.yaml and remedy.yaml (see there).
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  entropy_cost: 0.01
  lr_anneal_updates: 3125
  publish_every: 2
  max_updates: 3125  # 1M env steps (unroll 20 x batch 16 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
setter:
  algorithm: goal_gan
  publish_every: 10
  checkpoint_interval_s: 60
goal_gan:
  # Appendix D: MLP generator 3 x 64 (location tasks), discriminator 3 x 128, Adam 5e-4; the
  # noise has the goal's dimension.
  generator_hidden: [64, 64, 64]
  discriminator_hidden: [128, 128, 128]
  learning_rate: 0.0005
  # Florensa et al.: LSGAN a = -1, b = 1, c = 0; R_min = 0.1, R_max = 0.9; their code labels each
  # goal from 3 rollouts, trains on batches of 64 and pretrains towards uniform goals (500 steps).
  lsgan_a: -1
  lsgan_b: 1
  lsgan_c: 0
  attempts: 3
  r_min: 0.1
  r_max: 0.9
  batch_size: 64
  pretrain_steps: 500
  # One GAN step per newly labelled goal on the newest 300 (their round: 300 iterations on 300 goals).
  label_capacity: 300
  replay_ratio: 1
  # Appendix D's goal memory.
  memory_size: 10000
  memory_insert_probability: 0.01
  memory_fraction: 0.3333333333333333
