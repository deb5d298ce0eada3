// The config keys still to be moved into their owners' tables (config_table.h), each beside the
// options struct it fills: setter.* and judge.*. One YAML file drives all processes; this legacy
// list joins the registry like any other table.
// Do not add keys here: declare a new key in its component's table.
#include <vector>

#include "common/base/config_table.h"

namespace ssc {
namespace {

using T = ConfigType;

const std::vector<ConfigKey> kSchema = {
    // --- setter learner (paper section 3.3 and appendix A defaults).
    {"setter.conditioning", T::kString, "none", "what setter and judge see of the episode: none | resize4 (the env's 4x4x3 resize of the first observation, 48 floats) | resnet (a ResNet over the first observation, shared by setter and judge)", "none|resize4|resnet"},
    {"setter.blocks", T::kInt, "3", "RealNVP blocks (each: up to 3 affine couplings)", "[1,64]"},
    {"setter.hidden", T::kInt, "32", "hidden width of every coupling's highway networks (paper: 32 / 128 / 512)", "[1,65536]"},
    {"setter.highway_layers", T::kInt, "3", "highway layers in every coupling's scale and shift networks", "[0,64]"},
    {"setter.feature_scale", T::kFloat, "0.1", "constant multiplying the conditioning features before the setter sees them", "[0,inf)"},
    {"setter.edge_margin", T::kFloat, "0.01", "the setter's inverse clamps goals to this fraction of the half-range inside the goal box, so goals on a bound keep a finite log-density", "(0,0.5)"},
    {"setter.conditioning_channels", T::kIntList, "16,32,32", "resnet conditioning: channels per ResNet section", "[1,1024]"},
    {"setter.conditioning_blocks", T::kInt, "2", "resnet conditioning: residual blocks per section", "[0,64]"},
    {"setter.conditioning_torso", T::kInt, "256", "resnet conditioning: width of the feature vector after the ResNet", "[1,65536]"},
    {"setter.learning_rate", T::kFloat, "0.0003", "Adam learning rate of setter, judge, critic and conditioning net (paper: 3e-4 alchemy, 2e-4 3D)", "(0,inf)"},
    {"setter.batch_size", T::kInt, "64", "episode results per setter/judge step", "[1,65536]"},
    {"setter.replay_capacity", T::kInt, "10000", "most recent episode results kept for setter/judge steps (sampled uniformly)", "[1,100000000]"},
    {"setter.replay_ratio", T::kFloat, "1", "setter/judge steps per setter.batch_size newly received episode results", "(0,inf)"},
    {"setter.validity_noise", T::kFloat, "0.02", "validity noise xi ~ U(0, delta) per goal coordinate, delta as a fraction of that coordinate's range", "[0,1]"},
    {"setter.loss_validity", T::kBool, "true", "validity loss -log p(achieved goal + xi | f) on"},
    {"setter.validity_weight", T::kFloat, "1", "weight of the validity loss in the setter loss", "[0,inf)"},
    {"setter.loss_feasibility", T::kBool, "true", "feasibility loss (J(S(z,f)) - logit f)^2 on"},
    {"setter.feasibility_weight", T::kFloat, "1", "weight of the feasibility loss in the setter loss", "[0,inf)"},
    {"setter.feasibility_form", T::kString, "goal", "goal (paper): each goal's (J(S(z,f)) - logit f)^2 | blend: (1 - a) goal + a group, group = (logit(mean sigmoid J) - logit f)^2 over setter.feasibility_group goals that share f and the episode (a mixture of easy and hard goals can be feasible on average), a ramping from 0 to 1 as the judge's mean success on the batch's achieved goals goes from setter.feasibility_blend_from to _to", "goal|blend"},
    {"setter.feasibility_group", T::kInt, "8", "goals per shared f (and episode) in setter.feasibility_form=blend", "[1,65536]"},
    {"setter.feasibility_blend_from", T::kFloat, "0.5", "feasibility_form=blend: the judge's mean success on achieved goals below which the loss is the goal form", "[0,1]"},
    {"setter.feasibility_blend_to", T::kFloat, "0.8", "feasibility_form=blend: ... above which it is the group form (linear in between)", "[0,1]"},
    {"setter.loss_coverage", T::kBool, "true", "coverage loss log p(S(z,f) | f) on"},
    {"setter.coverage_weight", T::kFloat, "1", "weight of the coverage loss in the setter loss", "[0,inf)"},
    {"setter.loss_desirability", T::kBool, "false", "desirability on: a Wasserstein critic against the episodes' desired-goal samples, setter loss beta * E[D(S(z,f))]"},
    {"setter.desirability_weight", T::kFloat, "1", "desirability weight beta (paper: 5 colour pairs, 1.5 alchemy)", "[0,inf)"},
    {"setter.critic_hidden", T::kIntList, "64,64,64", "desirability critic MLP hidden widths", "[1,65536]"},
    {"setter.critic_clip", T::kFloat, "0.1", "critic parameters are clipped to [-c, c] before each setter step (Lipschitz)", "(0,inf)"},
    {"setter.entropy_floor_weight", T::kFloat, "0", "weight of the penalty max(0, H_min - H)^2 on the setter's entropy estimate H (0: off)", "[0,inf)"},
    {"setter.entropy_floor_gap", T::kFloat, "1", "H_min = entropy of the uniform distribution on the goal box minus this many nats", "[0,inf)"},
    {"setter.support_weight", T::kFloat, "0", "weight of a barrier mean relu(d^2 / r^2 - 1) on the setter's samples, d the distance to the nearest of the last setter.support_memory achieved goals (coordinates in units of the goal box's range), r = setter.support_radius: feasibility then meets a low f inside the region the solver has been where it can (0: off; conditioned setters choose the nearest goal among those of episodes with similar conditioning features)", "[0,inf)"},
    {"setter.support_radius", T::kFloat, "0.05", "setter.support_weight > 0: radius of the region around each remembered achieved goal, in units of the goal box's range", "(0,1]"},
    {"setter.support_memory", T::kInt, "4096", "setter.support_weight > 0: achieved goals remembered (the newest, from the setter learner's batches); each setter step searches them all for every sample, goal and conditioning features (4096: ~1.1 ms on bench_setter's 4.5 ms step for location finding, unconditioned)", "[1,65536]"},
    // The setter_learner process around the training step.
    {"setter.publish_every", T::kInt, "1", "publish setter parameters every N setter steps", "[1,inf]"},
    {"setter.max_updates", T::kInt, "0", "setter_learner stops after this many setter steps (0: run until stopped)", "[0,inf]"},
    {"setter.checkpoint_interval_s", T::kFloat, "60", "seconds between setter checkpoints (and one at shutdown)", "(0,inf)"},
    {"setter.keep_checkpoints", T::kInt, "3", "newest setter checkpoints kept on disk", "[1,100000]"},
    {"setter.density_every_updates", T::kInt, "0", "every N setter steps append the setter's density p(g | f) for f = 0.25, 0.5, 0.75 on a grid over the goal box to runs/<name>/setter_density.jsonl (2-D goals; 0: off)", "[0,inf]"},
    {"setter.density_grid", T::kInt, "32", "cells per side of the density grid", "[2,512]"},
    {"judge.hidden", T::kInt, "64", "judge MLP hidden units per layer", "[1,65536]"},
    {"judge.layers", T::kInt, "3", "judge MLP hidden layers", "[1,64]"},
    {"judge.feature_scale", T::kFloat, "0.000001", "constant multiplying the conditioning features before the judge sees them (paper: 1e-6 recoloured colour finding, 1e-7 alchemy)", "[0,inf)"},
    {"judge.logit_bound", T::kFloat, "0", "judge logit J = b tanh(raw / b) with this b, for the judge loss and the feasibility loss (0: unbounded, the paper)", "[0,inf)"},
};

const ConfigRegistrar kLegacyKeys("the legacy list (common/base/config_schema.cc)", kSchema);

}  // namespace
}  // namespace ssc
