# Condition "goal_gan" of the goal_gan study, alchemy: the Goal GAN goal source over the same
# solver, with its default settings (the goal source `goal_gan`; skipped with a message until the
# binaries register it). The Goal GAN does not see the episode: the paper did not run it on
# alchemy for that reason (section 4.4).
extends: ../alchemy.yaml
experiment:
  name: goal_gan_alchemy_goal_gan
actor:
  goal_source: goal_gan
