# The 3D room's single-colour finding (env/README.md, room3d) with oracle goals: the top colour of
# a pillow the agent can reach in this episode, as the renderer shades it. Sized to learn on 2
# cores: the NN library trains the paper's 72x96 solver at ~375 frames/s on one core, so this
# config renders 24x32 (the patch becomes 3x3, the same share of the view) and uses the small
# net of the location configs. Episodes are short (150 steps): a reachable pillow is at most a
# room's walk away (the expert needs ~60 steps on average, 20 to 120).
#   deploy/run_local.sh deploy/experiments/room3d/oracle_small.yaml
# Measured (RESULTS.md beside it): 2,600-3,500 frames/s with 1 actor on 2 cores, but at 2M env
# steps the policy is still uniform and eval success at the random policy's 0.01: this config
# does not learn yet.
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
  entropy_cost: 0.01
  publish_every: 2
  max_updates: 6250  # 2M env steps (unroll 20 x batch 16 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
