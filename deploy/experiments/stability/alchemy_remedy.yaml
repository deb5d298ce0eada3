# Condition "remedy" of the stability study, alchemy: the setter of alchemy.yaml with the remedy
# adopted on location finding (location/remedy.yaml's setter, judge and actor keys, every one
# written out): the blend feasibility form at weight 3, coverage weight 2, 8 setter steps per
# batch of results, f drawn with density 2f, the entropy floor and the support barrier, judge
# logits bounded to [-3, 3]. Measured on location finding only; here it is tried as it is.
extends: ../alchemy.yaml
experiment:
  name: stability_alchemy_remedy
actor:
  goal_source: setter
  feasibility_power: 2
setter:
  replay_ratio: 8
  feasibility_weight: 3
  feasibility_form: blend
  feasibility_group: 8
  feasibility_blend_from: 0.5
  feasibility_blend_to: 0.8
  coverage_weight: 2
  entropy_floor_weight: 10
  entropy_floor_gap: 1.2
  support_weight: 1
  support_radius: 0.04
  support_memory: 4096
judge:
  logit_bound: 3
