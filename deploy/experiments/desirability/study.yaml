# The desirability study (deploy/reproduce.sh desirability): read by deploy/lib/study.py.
title: "Alchemy: does targeting the desired distribution help?"
question: >
  When the tasks we want solved are known (alchemy's desired distribution: combining half of the
  episode's objects, its hardest goals), does a setter targeting them with the desirability loss
  teach them sooner than the untargeted setter, or than training on the desired goals alone? The
  paper (section 4.3, fig. 5) finds on alchemy that the desired goals alone learn earliest, the
  targeted setter then overtakes them and reaches mastery sooner, and targeting adds little over
  the untargeted setter there. Every checkpoint is evaluated on the desired distribution. The 3D
  colour pairs join this page when the 3D room exists.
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
