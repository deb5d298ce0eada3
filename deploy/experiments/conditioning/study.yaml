# The conditioning study (deploy/reproduce.sh conditioning): read by deploy/lib/study.py.
title: "Alchemy: does the setter need to see the episode?"
question: >
  Alchemy draws new object colours every episode, so the goals that can be achieved change from
  one episode to the next. Does a setter (and judge) that sees the episode's first observation
  teach better than one that does not, and than random goals? The paper (section 4.2, fig. 4b)
  finds the conditioned setter above the unconditioned one, the unconditioned one still well
  above random goals, and the conditioned setter close to the oracle. Conditioned two ways here:
  the ResNet over the observation (the paper's) and its 4x4x3 resize (the compressed input that
  did better on the recoloured 3D room, appendix). The recoloured 3D room (paper fig. 4a) is a
  group of its own.
domain_id: 202
groups:
  - name: alchemy
    title: "Alchemy, setter conditioning (paper fig. 4b)"
    notes: >
      No alchemy parameter is needed to make the env vary: every Reset places the objects anew
      and draws each object's two colours uniformly, so no two episodes share their achievable
      goals. The alchemy settings are deploy/experiments/alchemy.yaml's.
    checkpoints: 12
    oracle: oracle
    conditions:
      - {name: resnet, config: resnet.yaml, label: "conditioned (ResNet)", what: "setter and judge see the first observation through their shared ResNet"}
      - {name: resize4, config: resize4.yaml, label: "conditioned (4x4 resize)", what: "... through its 4x4x3 resize"}
      - {name: none, config: none.yaml, label: "unconditioned", what: "the setter sees only f"}
      - {name: uniform, config: uniform.yaml, label: "uniform goals", what: "random goals, uniform over [0,1]^4"}
      - {name: oracle, config: oracle.yaml, label: "oracle", what: "the env's valid goals (run twice: the noise floor)"}
    compare: [[resnet, none], [resize4, none], [resnet, resize4], [none, uniform], [resnet, uniform], [resnet, oracle]]
    paper_ordering: "conditioned above unconditioned above uniform goals, conditioned close to the oracle"
    paper_claims: [[resnet, none], [none, uniform], [resnet, uniform]]
    paper_ties: [[resnet, oracle]]
  - name: room3d_recoloured
    title: "Recoloured 3D room, setter conditioning (paper fig. 4a)"
    notes: >
      The small 3D config (deploy/experiments/room3d.yaml) in the recoloured room
      (env.params.task=recoloured: every surface in one of two random colours per episode), with
      the paper's recoloured setter (hidden 128, judge feature scale 1e-6). Eval: uniform colours.
    checkpoints: 12
    oracle: oracle
    set: ["env.params.task=recoloured", "setter.hidden=128"]
    conditions:
      - {name: resnet, config: room3d_resnet.yaml, label: "conditioned (ResNet)", what: "setter and judge see the first observation through their shared ResNet"}
      - {name: resize4, config: room3d_resize4.yaml, label: "conditioned (4x4 resize)", what: "... through its 4x4x3 resize"}
      - {name: none, config: room3d_none.yaml, label: "unconditioned", what: "the setter sees only f"}
      - {name: uniform, config: room3d_uniform.yaml, label: "uniform goals", what: "random goals, uniform over [0,1]^3"}
      - {name: oracle, config: room3d_oracle.yaml, label: "oracle", what: "the env's oracle goals (run twice: the noise floor)"}
    compare: [[resnet, none], [resize4, none], [resize4, resnet], [none, uniform], [resnet, uniform], [resnet, oracle]]
    paper_ordering: "conditioned above unconditioned above uniform goals; the 4x4 resize above the ResNet"
    paper_claims: [[resnet, none], [none, uniform], [resnet, uniform], [resize4, resnet]]
