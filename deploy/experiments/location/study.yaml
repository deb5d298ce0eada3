# The location study (deploy/reproduce.sh location): read by deploy/lib/study.py. Its conditions
# are the configs beside this file, unchanged; RESULTS.md's hand-written part reports the
# curriculum bench's 122 runs (runs.jsonl), and reproduce.sh fills its generated section.
title: "Location finding: does the setter's curriculum teach as fast as oracle goals?"
question: >
  On 2D location finding, does the setter's curriculum teach the solver as fast as the oracle's
  goals, and does it stay on the room after mastery?
domain_id: 205
groups:
  - name: location
    title: "Location finding, 1.2M env steps (the curriculum bench's budget)"
    frames: 1200000
    frames_per_minute: 250000
    checkpoints: 6
    oracle: oracle
    reach_table: true
    heat_map: remedy
    # As the curriculum bench measured runs.jsonl: 8 x 8 density points per room cell, a snapshot
    # every 200 setter steps.
    set: ["setter.density_every_updates=200", "setter.density_grid=128"]
    conditions:
      - {name: remedy, config: remedy.yaml, label: "remedy", what: "the setter with the adopted remedy (the main job)"}
      - {name: paper, config: paper.yaml, label: "paper's losses", what: "the setter with the paper's losses exactly"}
      - {name: uniform, config: uniform.yaml, label: "uniform goals", what: "uniform over the whole 16x16 box"}
      - {name: oracle, config: oracle.yaml, label: "oracle", what: "uniform over the room (run twice: the noise floor)"}
    compare: [[remedy, oracle], [paper, oracle], [remedy, paper], [remedy, uniform], [paper, uniform]]
    # The paper shows this task's curriculum (a supplementary heat map), not an ordering against
    # the oracle: its claim here is only that the curriculum beats uniform goals.
    paper_ordering: "the setter's curriculum above uniform goals"
    paper_claims: [[paper, uniform]]
