# The losses study (deploy/reproduce.sh losses): read by deploy/lib/study.py, not a process config.
# Conditions are the configs beside this file; compare lists the paired comparisons the page
# reports (A minus B); paper_claims the paper's orderings (A beats B) the verdict checks,
# paper_ties the pairs the paper finds alike.
title: "Alchemy: are all three setter losses needed?"
question: >
  On grid-world alchemy (paper appendix B.2), does the setter need all of its losses: validity (V),
  feasibility (F) and coverage (C)? The paper (section 4.1, fig. 3a) lesions each: on alchemy the
  validity and coverage losses are necessary, while feasibility is not necessary but makes the
  runs more consistent. Each condition here is the same solver and setter with a subset of the
  losses, against the oracle's goals. The 3D colour tasks (single colours, colour pairs; fig.
  3b-c) are groups of their own: there various subsets suffice for single colours, while for
  colour pairs, where fewer goals are possible and most need an object carried, removing any
  loss makes the solver substantially worse.
domain_id: 201
groups:
  - name: alchemy
    title: "Alchemy, the setter's losses lesioned (paper fig. 3a)"
    notes: >
      The alchemy settings (objects, epsilon, episode length, net sizes, budget) are those of
      deploy/experiments/alchemy.yaml, shared by every alchemy study; they are smaller than the
      paper's (which trains for billions of env steps with a larger solver), to fit a run in at
      most an hour on 2 cores.
    checkpoints: 12
    oracle: oracle
    conditions:
      - {name: vfc, config: vfc.yaml, label: "V+F+C", what: "the setter with all three losses"}
      - {name: vf, config: vf.yaml, label: "V+F", what: "without coverage"}
      - {name: vc, config: vc.yaml, label: "V+C", what: "without feasibility"}
      - {name: fc, config: fc.yaml, label: "F+C", what: "without validity"}
      - {name: v, config: v.yaml, label: "V", what: "validity only"}
      - {name: f, config: f.yaml, label: "F", what: "feasibility only"}
      - {name: c, config: c.yaml, label: "C", what: "coverage only"}
      - {name: oracle, config: oracle.yaml, label: "oracle", what: "the env's valid goals (run twice: the noise floor)"}
    compare: [[vfc, vf], [vfc, vc], [vfc, fc], [vfc, v], [vfc, f], [vfc, c], [vfc, oracle]]
    paper_ordering: "V+F+C above every lesion without validity or coverage; V+C close to V+F+C"
    paper_claims: [[vfc, vf], [vfc, fc], [vfc, v], [vfc, f], [vfc, c]]
    paper_ties: [[vfc, vc]]
  - name: room3d_colour
    title: "3D room, single colours, the setter's losses lesioned (paper fig. 3b)"
    notes: >
      The small 3D config (deploy/experiments/room3d.yaml over room3d/oracle_small.yaml: 24x32
      render, the location solver, 150-step episodes, 3M env steps), not the paper's 72x96 room,
      solver and billions of steps. Eval: uniform colours (the env's eval distribution; most are
      not in the room).
    checkpoints: 12
    oracle: oracle
    conditions:
      - {name: vfc, config: room3d_vfc.yaml, label: "V+F+C", what: "the setter with all three losses"}
      - {name: vf, config: room3d_vf.yaml, label: "V+F", what: "without coverage"}
      - {name: vc, config: room3d_vc.yaml, label: "V+C", what: "without feasibility"}
      - {name: fc, config: room3d_fc.yaml, label: "F+C", what: "without validity"}
      - {name: v, config: room3d_v.yaml, label: "V", what: "validity only"}
      - {name: f, config: room3d_f.yaml, label: "F", what: "feasibility only"}
      - {name: c, config: room3d_c.yaml, label: "C", what: "coverage only"}
      - {name: oracle, config: room3d_oracle.yaml, label: "oracle", what: "the env's oracle goals (run twice: the noise floor)"}
    compare: [[vfc, vf], [vfc, vc], [vfc, fc], [vfc, v], [vfc, f], [vfc, c], [vfc, oracle]]
    paper_ordering: "various subsets of the losses suffice for single colours"
    paper_ties: [[vfc, vc], [vfc, vf], [vfc, fc]]
  - name: room3d_pair
    title: "3D room, colour pairs, the setter's losses lesioned (paper fig. 3c)"
    notes: >
      As room3d_colour with env.params.task=colour_pair: two patches beside the centre must each
      match their colour, which mostly needs one pillow carried beside another.
    checkpoints: 12
    oracle: oracle
    set: ["env.params.task=colour_pair"]
    conditions:
      - {name: vfc, config: room3d_vfc.yaml, label: "V+F+C", what: "the setter with all three losses"}
      - {name: vf, config: room3d_vf.yaml, label: "V+F", what: "without coverage"}
      - {name: vc, config: room3d_vc.yaml, label: "V+C", what: "without feasibility"}
      - {name: fc, config: room3d_fc.yaml, label: "F+C", what: "without validity"}
      - {name: v, config: room3d_v.yaml, label: "V", what: "validity only"}
      - {name: f, config: room3d_f.yaml, label: "F", what: "feasibility only"}
      - {name: c, config: room3d_c.yaml, label: "C", what: "coverage only"}
      - {name: oracle, config: room3d_oracle.yaml, label: "oracle", what: "the env's oracle goals (run twice: the noise floor)"}
    compare: [[vfc, vf], [vfc, vc], [vfc, fc], [vfc, v], [vfc, f], [vfc, c], [vfc, oracle]]
    paper_ordering: "V+F+C above every lesion on colour pairs"
    paper_claims: [[vfc, vf], [vfc, vc], [vfc, fc], [vfc, v], [vfc, f], [vfc, c]]
