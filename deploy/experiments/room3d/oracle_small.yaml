# The 3D room's single-colour finding (env/README.md, room3d) with oracle goals: colours this
# episode's room shows. Half of them are the top of a pillow the agent can reach (walk up and
# centre it: a random policy finds 3% of them in 150 steps), half the colour of a whole face in
# view from the start (walls, floor, furniture, pillows; turn and look: a random policy finds
# 40%), so the reward is frequent enough to learn from at this budget and the skill carries to
# the pillows. Sized to learn on 2 cores: the NN library trains the paper's 72x96 solver at
# ~375 frames/s on one core, so this config renders 24x32 (the patch becomes 3x3, the same share
# of the view) and uses the small net of the location configs. Episodes are short (150 steps):
# a reachable pillow is at most a room's walk away (the expert needs ~60 steps, 20 to 120).
#   deploy/run_local.sh deploy/experiments/room3d/oracle_small.yaml
# Measured: RESULTS.md beside it.
experiment:
  name: room3d_oracle_small
  seed: 1
transport:
  domain_id: 40
  lease_s: 3
env:
  name: room3d
  params:
    task: colour
    height: 24
    width: 32
    pillows: 6
    max_steps: 150
    oracle_views: 0.5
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
  eval_envs: 2  # + 2 envs on the eval distribution (uniform colours), never trained on
learner:
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  # 0.001, not the location configs' 0.01: on alchemy, whose one-step advantages are as small,
  # 0.01 held the same solver's policy at uniform (deploy/experiments/alchemy/RESULTS.md).
  entropy_cost: 0.001
  publish_every: 2
  # 6M env steps (unroll 20 x batch 16 per update): 11-14 min alone at 7,000-10,000 frames/s
  # (2 actors, 2 cores). Eval success is flat from 2M on (RESULTS.md); 3M left seed 3 at 2.9x the
  # random policy, 6M left seeds 5 and 6 at 3.7x and 3.3x on the same 5,000 episodes.
  max_updates: 18750
  # Linearly to 0 at the budget: at a constant rate the policy kept moving to the end (seed 1,
  # eval success 0.046 at 2.4M env steps, 0.024 at 3M; RESULTS.md beside this file).
  lr_anneal_updates: 18750
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
