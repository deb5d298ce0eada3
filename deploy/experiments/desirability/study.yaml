# The desirability study (deploy/reproduce.sh desirability): read by deploy/lib/study.py.
title: "Alchemy: does targeting the desired distribution help?"
question: >
  When the tasks we want solved are known (alchemy's desired distribution: combining half of the
  episode's objects, its hardest goals), does a setter targeting them with the desirability loss
  teach them sooner than the untargeted setter, or than training on the desired goals alone? The
  paper (section 4.3, fig. 5) finds on alchemy that the desired goals alone learn earliest, the
  targeted setter then overtakes them and reaches mastery sooner, and targeting adds little over
  the untargeted setter there. On the 3D colour pairs (fig. 5a) the desired pairs alone teach
  nothing, the untargeted setter learns them eventually and the targeted one much sooner. Every
  checkpoint is evaluated on the desired distribution.
domain_id: 203
groups:
  - name: alchemy
    title: "Alchemy, eval on the desired distribution (paper fig. 5)"
    notes: >
      Success is measured on the desired goals (solver_eval --goals desired), not the eval
      distribution. The alchemy settings are deploy/experiments/alchemy.yaml's; with its objects,
      half of them is the size of the desired subsets.
    checkpoints: 12
    eval: desired
    oracle: oracle
    conditions:
      - {name: targeted, config: targeted.yaml, label: "targeted setter", what: "validity, feasibility, coverage and desirability"}
      - {name: untargeted, config: untargeted.yaml, label: "untargeted setter", what: "validity, feasibility, coverage"}
      - {name: desired, config: desired.yaml, label: "desired goals only", what: "trained on the desired distribution itself"}
      - {name: oracle, config: oracle.yaml, label: "oracle", what: "the env's valid goals (run twice: the noise floor)"}
    compare: [[targeted, untargeted], [targeted, desired], [untargeted, desired], [targeted, oracle]]
    paper_ordering: "the targeted setter above desired-only goals by the end of training, and close to the untargeted one"
    paper_claims: [[targeted, desired]]
    paper_ties: [[targeted, untargeted]]
  - name: room3d_pair
    title: "3D colour pairs, eval on the desired pairs (paper fig. 5a)"
    notes: >
      The small 3D config (deploy/experiments/room3d.yaml) on colour pairs
      (env.params.task=colour_pair); the desired distribution is the pairs of the 12 bright
      colours (3 primaries, 3 secondaries, each also moved 0.3 toward mid grey), which a random
      policy rarely shows.
    checkpoints: 12
    eval: desired
    oracle: oracle
    set: ["env.params.task=colour_pair"]
    conditions:
      - {name: targeted, config: room3d_targeted.yaml, label: "targeted setter", what: "validity, feasibility, coverage and desirability"}
      - {name: untargeted, config: room3d_untargeted.yaml, label: "untargeted setter", what: "validity, feasibility, coverage"}
      - {name: desired, config: room3d_desired.yaml, label: "desired goals only", what: "trained on the desired pairs themselves"}
      - {name: oracle, config: room3d_oracle.yaml, label: "oracle", what: "the env's oracle goals (run twice: the noise floor)"}
    compare: [[targeted, untargeted], [targeted, desired], [untargeted, desired], [targeted, oracle]]
    paper_ordering: "targeted above untargeted above desired-only goals, which do not learn"
    paper_claims: [[targeted, untargeted], [targeted, desired], [untargeted, desired]]
