# The stability study (deploy/reproduce.sh stability): read by deploy/lib/study.py.
title: "Stability after mastery: the paper's losses against the remedy"
question: >
  Past mastery, the paper's setter losses fold the setter's mass onto the edge of what the solver
  can do (location finding: deploy/experiments/location/RESULTS.md). Does the adopted remedy keep
  the solver's eval success where the paper's losses let it fall, to 3M env steps on location
  finding and at the alchemy budget? The paper reports no such comparison (it notes the
  unconditioned alchemy setter's instability, section 4.2); this checks the repository's remedy.
domain_id: 206
groups:
  - name: location
    title: "Location finding to 3M env steps"
    frames: 3000000
    frames_per_minute: 250000
    checkpoints: 15
    oracle: oracle
    set: ["setter.density_every_updates=200", "setter.density_grid=128"]
    conditions:
      - {name: paper, config: location_paper.yaml, label: "paper's losses", what: "location/paper.yaml"}
      - {name: remedy, config: location_remedy.yaml, label: "remedy", what: "location/remedy.yaml"}
      - {name: oracle, config: location_oracle.yaml, label: "oracle", what: "location/oracle.yaml (run twice: the noise floor)"}
    compare: [[remedy, paper], [remedy, oracle], [paper, oracle]]
  - name: alchemy
    title: "Alchemy at its budget"
    checkpoints: 12
    oracle: oracle
    conditions:
      - {name: paper, config: alchemy_paper.yaml, label: "paper's losses", what: "alchemy.yaml's setter"}
      - {name: remedy, config: alchemy_remedy.yaml, label: "remedy", what: "the location remedy's keys over it"}
      - {name: oracle, config: alchemy_oracle.yaml, label: "oracle", what: "the env's valid goals (run twice: the noise floor)"}
    compare: [[remedy, paper], [remedy, oracle], [paper, oracle]]
