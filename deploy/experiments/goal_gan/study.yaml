# The goal_gan study (deploy/reproduce.sh goal_gan): read by deploy/lib/study.py.
title: "Setter-solver against the Goal GAN"
question: >
  Does the setter teach as well as the Goal GAN (Florensa et al. 2018, paper appendix D), the
  closest earlier curriculum? The paper (section 4.4, fig. 6) finds the two similar on location
  finding and the setter better on the 3D colour tasks; it did not run the Goal GAN on alchemy,
  whose valid goals change every episode while the GAN sees none of it. Here: location finding
  (the L-shaped room) and alchemy, each against the oracle.
domain_id: 204
groups:
  - name: location
    title: "Location finding (paper fig. 6a, in 2D)"
    notes: >
      The Goal GAN conditions take the goal source `goal_gan` and its location config
      (deploy/experiments/location/goal_gan.yaml); reproduce.sh names a condition whose goal source
      the binaries do not register, or whose config is missing, as not run, and runs the others.
    frames: 1200000
    frames_per_minute: 250000
    checkpoints: 6
    oracle: oracle
    reach_table: true
    set: ["setter.density_every_updates=200", "setter.density_grid=128"]
    conditions:
      - {name: setter, config: location_setter.yaml, label: "setter (remedy)", what: "the main job's setter, location/remedy.yaml"}
      - {name: goal_gan, config: location_goal_gan.yaml, label: "Goal GAN", what: "the Goal GAN goal source, location/goal_gan.yaml"}
      - {name: oracle, config: location_oracle.yaml, label: "oracle", what: "the room's cells uniformly (run twice: the noise floor)"}
    compare: [[setter, goal_gan], [setter, oracle], [goal_gan, oracle]]
    paper_ordering: "the setter and the Goal GAN alike on location finding"
    paper_ties: [[setter, goal_gan]]
  - name: alchemy
    title: "Alchemy (not in the paper)"
    checkpoints: 12
    oracle: oracle
    conditions:
      - {name: setter, config: alchemy_setter.yaml, label: "setter", what: "the paper's losses, conditioned on the first observation"}
      - {name: goal_gan, config: alchemy_goal_gan.yaml, label: "Goal GAN", what: "the Goal GAN goal source (sees no observation)"}
      - {name: oracle, config: alchemy_oracle.yaml, label: "oracle", what: "the env's valid goals (run twice: the noise floor)"}
    compare: [[setter, goal_gan], [setter, oracle], [goal_gan, oracle]]
