# Condition "goal_gan" of the goal_gan study, location finding: the Goal GAN baseline (paper
# appendix D; Florensa et al. 2018) as deploy/experiments/location/goal_gan.yaml runs it (the
# goal source `goal_gan`). Until that config and goal source exist, reproduce.sh skips this
# condition and says so on the page.
extends: ../location/goal_gan.yaml
experiment:
  name: goal_gan_location_goal_gan
