# The setter-solver curriculum on 2D location finding (paper appendix A, supplementary figure
# on the curriculum heat map): the L-shaped room fills the bottom-left of a 16x16 goal box; the
# setter (RealNVP, unconditioned: the room is the same every episode) learns where the room is
# (validity), how hard each goal is for the solver through the judge (feasibility), and to
# spread out (coverage). The solver is the small net of location_oracle.yaml.
#   deploy/run_local.sh deploy/experiments/location_setter.yaml
# These are the paper's losses. Past mastery (beyond this job's 1M env steps) they fold the
# setter's mass onto the room's edge; the remedy measured in tests/bench/curriculum (the paper's
# per-goal feasibility loss while the solver learns, its group form once the judge says the
# solver reaches where it goes; a stronger coverage loss; each episode's f drawn with density 2f,
# so fewer of the solver's goals are ones it cannot reach; a floor on the setter's entropy, so it
# does not dwell on the room's corner block before the arms; a barrier on the region the solver
# has been, so a low f is met inside the room while the solver still fails there) keeps the
# room covered and calibrated on 18 of 20 seeds and, over those twenty, teaches it faster than
# the oracle's goals (tests/bench/curriculum/README.md):
#   deploy/run_local.sh deploy/experiments/location_setter.yaml --set setter.feasibility_form=blend \
#     --set setter.feasibility_weight=3 --set setter.coverage_weight=2 --set judge.logit_bound=3 \
#     --set setter.replay_ratio=8 --set actor.feasibility_power=2 \
#     --set setter.entropy_floor_weight=10 --set setter.entropy_floor_gap=1.2 \
#     --set setter.support_weight=1 --set setter.support_radius=0.04
experiment:
  name: location_setter
  seed: 1
transport:
  domain_id: 19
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
  goal_source: setter
  eval_envs: 2  # + 2 envs on the eval distribution, never trained on
learner:
  # 16, not 8: the blend remedy (without its coverage weight) first reached eval 0.95 at 0.6M / 0.8M / 1.0M (seeds 1, 3, 4)
  # against 1.2M / 1.0M / 1.4M at 8; the oracle and the paper's losses move by a checkpoint
  # either way (tests/bench/curriculum/README.md).
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  # 0.01, not 0.005: with checkpoints every 16k steps the oracle's solver at 0.005 oscillates
  # between ~1.0 and below 0.2 while it learns (6 and 11 checkpoints below 0.8 after first
  # reaching 0.9, seeds 1 and 2); at 0.01, 3 and 1, and it reaches 0.95 no later
  # (tests/bench/curriculum/README.md).
  entropy_cost: 0.01
  lr_anneal_updates: 3125  # linearly to 0 at 1M env steps: late transient collapses otherwise
  publish_every: 2
  max_updates: 3125  # 1M env steps (unroll 20 x batch 16 per update)
  checkpoint_interval_s: 60
metrics:
  report_interval_s: 5
setter:
  hidden: 32
  batch_size: 64
  replay_capacity: 5000
  replay_ratio: 1
  learning_rate: 0.0003
  publish_every: 5
  density_every_updates: 100  # ~5 snapshots over this job's ~500 setter steps: the heat map's columns
  checkpoint_interval_s: 60
