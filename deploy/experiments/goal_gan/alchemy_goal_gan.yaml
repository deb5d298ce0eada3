# Condition "goal_gan" of the goal_gan study, alchemy: the Goal GAN baseline (paper appendix D;
# Florensa et al. 2018) over the same solver and budget (../alchemy.yaml). The Goal GAN does not
# see the episode: the paper did not run it on alchemy for that reason (section 4.4). Its
# settings are those of the location Goal GAN (../location/goal_gan.yaml, where each is
# explained), since appendix D sizes it only for location tasks: generator 3 x 64,
# discriminator 3 x 128, Adam 5e-4, LSGAN (-1, 1, 0), intermediate when 0.1 < success < 0.9
# over 3 attempts, a memory of 10,000 goals fed with probability 0.01 and drawn a third of the
# time.
extends: ../alchemy.yaml
experiment:
  name: goal_gan_alchemy_goal_gan
actor:
  goal_source: goal_gan
setter:
  algorithm: goal_gan
  publish_every: 10
goal_gan:
  generator_hidden: [64, 64, 64]
  discriminator_hidden: [128, 128, 128]
  learning_rate: 0.0005
  lsgan_a: -1
  lsgan_b: 1
  lsgan_c: 0
  attempts: 3
  r_min: 0.1
  r_max: 0.9
  batch_size: 64
  pretrain_steps: 500
  label_capacity: 300
  replay_ratio: 1
  memory_size: 10000
  memory_insert_probability: 0.01
  memory_fraction: 0.3333333333333333
