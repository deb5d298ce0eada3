# Condition "remedy" of the location-finding curriculum (RESULTS.md beside this file), the main
# job: the setter-solver curriculum of paper.yaml with the measured remedy against the paper's
# losses' collapse after mastery (remedy S of the curriculum bench). Every setter key it relies
# on is written out below, defaults included, so the condition does not move with a default.
# The paper's losses fold the setter's mass onto the room's edge once the solver has mastered
# it (room cells holding mass at f = 0.5: 69-75 of 75 at their peak, 13-23 by 3M env steps on
# seeds 3-14); with this the six 3M runs (seeds 3, 4) hold 74-75. Paired with oracle.yaml by seed at one
# budget (seeds 3-36) its solver reaches eval 0.95 no later on 30 of 34 seeds, 71k env steps
# earlier on average (95% interval [-132k, -9k]), and ties the oracle's mean eval to 1M.
#   deploy/run_local.sh deploy/experiments/location/remedy.yaml
experiment:
  name: location_remedy
  seed: 1
transport:
  domain_id: 20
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
  # Each episode's f drawn with density 2f instead of U(0,1) (the setter's losses keep
  # f ~ U(0,1)): the solver gets fewer goals it cannot reach; first 0.95 at 0.8M on both tuning
  # seeds against 1.2M / 0.8M with U(0,1).
  feasibility_power: 2
learner:
  # 16, not 8: the blend remedy (without its coverage weight) first reached eval 0.95 at 0.6M / 0.8M / 1.0M (seeds 1, 3, 4)
  # against 1.2M / 1.0M / 1.4M at 8; the oracle and the paper's losses move by a checkpoint
  # either way (curriculum bench, 3M env steps, 200k checkpoints).
  batch_size: 16
  learning_rate: 0.0006
  rmsprop_epsilon: 0.00001
  # 0.01, not 0.005: with checkpoints every 16k steps the oracle's solver at 0.005 oscillates
  # between ~1.0 and below 0.2 while it learns (6 and 11 checkpoints below 0.8 after first
  # reaching 0.9, seeds 1 and 2); at 0.01, 3 and 1, and it reaches 0.95 no later.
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
  # 8 setter steps per batch of new results: with 1 the flow has not grown the density on the
  # room's cells along the box's walls by 3M env steps (the atan squashing needs |x| > 5 there).
  replay_ratio: 8
  learning_rate: 0.0003
  publish_every: 5
  density_every_updates: 100  # ~5 snapshots over this job's ~500 setter steps: the heat map's columns
  checkpoint_interval_s: 60
  # The setter loss: validity + 3 x feasibility + 2 x coverage (paper section 3.3), plus the
  # entropy floor and the support barrier; no desirability (location finding has no desired
  # goal distribution).
  loss_validity: true
  validity_weight: 1
  validity_noise: 0.02
  loss_feasibility: true
  feasibility_weight: 3
  # The blend form: the paper's per-goal loss (each goal at feasibility f) while the solver
  # learns, moving to the group form (8 goals sharing f feasible f on average) as the judge's
  # mean success on achieved goals rises from 0.5 to 0.8. Once the solver has mastered the room
  # the setter then meets a low f with goals outside it instead of folding onto the room's edge.
  feasibility_form: blend
  feasibility_group: 8
  feasibility_blend_from: 0.5
  feasibility_blend_to: 0.8
  loss_coverage: true
  coverage_weight: 2  # the flow's density on the cells along the box's walls grows sooner than at 1
  loss_desirability: false
  # A floor on the setter's entropy at the box's uniform entropy minus 1.2 nats (4.35, about that
  # of the uniform law on the room's 75 cells): without it the calibrated setter spends the first
  # ~0.7M steps with 75-95% of its f = 0.75 mass on the room's corner block while the solver's
  # eval failures are on the two arms (first 0.95 at 0.5M on both tuning seeds against 0.6-0.7M).
  entropy_floor_weight: 10
  entropy_floor_gap: 1.2
  # A barrier on the region the solver has been (radius 0.04 of the box's range, 0.64 of a cell,
  # around each of the last 4096 achieved goals): the low-f goals stay in the room while the
  # solver still fails there, instead of going past its walls. Its cost is calibration at low f
  # (success 0.21-0.29 in the f < 0.25 bucket, against ~0.15).
  support_weight: 1
  support_radius: 0.04
  support_memory: 4096
judge:
  # Judge logits bounded to [-3, 3]: the judge's gradient stays alive where the solver has
  # mastered the room and the unbounded logits saturate.
  logit_bound: 3
