# The conditioning study (deploy/reproduce.sh conditioning): read by deploy/lib/study.py.
title: "Alchemy: does the setter need to see the episode?"
question: >
  Alchemy draws new object colours every episode, so the goals that can be achieved change from
  one episode to the next. Does a setter (and judge) that sees the episode's first observation
  teach better than one that does not, and than random goals? The paper (section 4.2, fig. 4b)
  finds the conditioned setter above the unconditioned one, the unconditioned one still well
  above random goals, and the conditioned setter close to the oracle. Conditioned two ways here:
  the ResNet over the observation (the paper's) and its 4x4x3 resize (the compressed input that
  did better on the recoloured 3D room, appendix). The same study on the recoloured 3D room joins
  this page when that environment exists.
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
