# The 3D room at the paper's size (appendix B.3): 72x96 frames, 500-step episodes, the paper's
# solver net (the solver.* defaults: ResNet 16-32-32 with 2 blocks a section, torso 256, LSTM
# 256), single-colour finding on oracle goals. It runs on 2 cores but learns slowly there:
# measured 364-402 frames/s with 2 actors (RESULTS.md beside it), the NN library's ~375 a core;
# oracle_small.yaml beside it is the one sized for 2 cores. Change env.params.task (colour_pair, recoloured, recoloured_pair,
# location) and actor.goal_source (setter, uniform, desired) for the paper's other conditions.
#   deploy/run_local.sh deploy/experiments/room3d/paper.yaml
experiment:
  name: room3d_paper
  seed: 1
transport:
  domain_id: 41
  lease_s: 3
env:
  name: room3d
  params:
    task: colour
    height: 72
    width: 96
    max_steps: 500
actor:
  num_envs: 8
  unroll_length: 20
  goal_source: oracle
  eval_envs: 2
learner:
  batch_size: 16
  max_updates: 100000
  checkpoint_interval_s: 120
metrics:
  report_interval_s: 10
