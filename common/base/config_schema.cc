// Every config key of every process, with its default and a one-line meaning. One YAML file
// drives all processes, so the schema is the union; a key not listed here is rejected.
// Add a key here when a module starts reading it.
#include <array>

#include "common/base/config.h"

namespace ssc {
namespace {

using T = ConfigType;

constexpr ConfigKey kSchema[] = {
    // --- experiment: names the DDS partition and the run directory runs/<name>/.
    {"experiment.name", T::kString, "default", "experiment name: DDS partition and run directory runs/<name>/"},
    {"experiment.seed", T::kInt, "1", "master seed; every process derives its own streams from it"},
    {"experiment.run_root", T::kString, "runs", "parent folder of run directories"},

    // --- transport: Cyclone DDS, configured from here (a user never edits XML).
    {"transport.domain_id", T::kInt, "0", "DDS domain id (0..232)"},
    {"transport.interface", T::kString, "lo", "network interface name or address (lo for localhost)"},
    {"transport.hosts_file", T::kString, "", "file with one peer host per line (multi-host); empty: localhost only"},
    {"transport.max_participants", T::kInt, "100", "MaxAutoParticipantIndex: processes per host (< 120)"},
    {"transport.trajectory_queue", T::kInt, "32", "trajectory samples a reader buffers per writer before backpressure (8 makes small samples round-trip bound: 1.8k/s vs 6.4k/s at 150 kB)"},
    {"transport.episode_queue", T::kInt, "256", "episode-result samples buffered per writer before backpressure"},
    {"transport.heartbeat_interval_s", T::kFloat, "0.01", "reliable writers' heartbeat interval (Cyclone default 0.1): acknowledgements answer heartbeats, so this bounds how long an actor waits for them"},
    {"transport.take_coalesce_us", T::kInt, "200", "trajectory / episode readers: after waking for a sample, wait this long so one take gets the samples right behind it (0: take at once)"},
    {"transport.lease_s", T::kFloat, "10", "liveliness lease: how soon peers notice a killed process"},
    {"transport.write_timeout_s", T::kFloat, "5", "max_blocking_time: how long a reliable write waits for reader capacity before it counts a drop"},

    // --- env: created through the env registry.
    {"env.name", T::kString, "location2d", "registered environment name (env_view --list shows them)"},
    {"env.params", T::kOpenMap, "", "environment parameters, validated by the env (env.params.NAME)"},

    // --- solver network (paper appendix A defaults).
    {"solver.channels", T::kIntList, "16,32,32", "ResNet section channels"},
    {"solver.blocks", T::kInt, "2", "residual blocks per ResNet section"},
    {"solver.torso", T::kInt, "256", "linear layer after the ResNet"},
    {"solver.goal_embed", T::kInt, "64", "linear goal embedding width"},
    {"solver.lstm", T::kInt, "256", "LSTM hidden units"},
    {"solver.policy_hidden", T::kInt, "64", "policy MLP hidden units"},
    {"solver.value_hidden", T::kInt, "128", "value MLP hidden units"},

    // --- actor.
    {"actor.num_envs", T::kInt, "8", "environments per actor, stepped with one batched inference"},
    {"actor.unroll_length", T::kInt, "20", "steps per published trajectory (T)"},
    {"actor.goal_source", T::kString, "oracle", "random | oracle (later: setter, desired, goal_gan)"},
    {"actor.max_frames", T::kInt, "0", "stop after this many env steps (0: run until stopped)"},
    {"actor.param_wait_report_s", T::kFloat, "5", "report 'waiting for learner' after this many seconds without parameters"},
    {"actor.eval_fraction", T::kFloat, "0", "fraction of episodes run on the fixed eval goal distribution"},
    {"actor.threads", T::kInt, "1", "compute threads for inference"},
    {"actor.max_unacked_unrolls", T::kInt, "2", "unrolls published before waiting for the learner to acknowledge them (bounds policy lag)"},
    {"actor.wait_for_params", T::kBool, "true", "wait for the learner's first parameters before acting (false: act with own initial parameters, version -1, never trained on)"},

    // --- solver learner (IMPALA, V-trace; REFERENCE.md defaults).
    {"learner.batch_size", T::kInt, "16", "trajectories per update (B)"},
    {"learner.learning_rate", T::kFloat, "0.0002", "RMSProp learning rate"},
    {"learner.lr_anneal_updates", T::kInt, "0", "anneal the learning rate linearly to 0 over this many updates, then hold 0 (IMPALA's schedule; 0: constant)"},
    {"learner.rmsprop_decay", T::kFloat, "0.99", "RMSProp decay"},
    {"learner.rmsprop_epsilon", T::kFloat, "0.01", "RMSProp epsilon"},
    {"learner.grad_clip", T::kFloat, "40", "global gradient-norm clip (0: off)"},
    {"learner.discount", T::kFloat, "0.99", "discount gamma"},
    {"learner.baseline_cost", T::kFloat, "0.5", "value loss weight"},
    {"learner.entropy_cost", T::kFloat, "0.01", "entropy regulariser weight"},
    {"learner.rho_bar", T::kFloat, "1", "V-trace rho clip"},
    {"learner.c_bar", T::kFloat, "1", "V-trace c clip"},
    {"learner.pg_rho_bar", T::kFloat, "1", "policy-gradient rho clip"},
    {"learner.publish_every", T::kInt, "1", "publish parameters every N updates"},
    {"learner.checkpoint_interval_s", T::kFloat, "60", "seconds between checkpoints (and one at shutdown)"},
    {"learner.max_updates", T::kInt, "0", "stop after this many updates (0: run until stopped)"},
    {"learner.threads", T::kInt, "1", "compute threads"},
    {"learner.checkpoint_every_updates", T::kInt, "0", "also checkpoint every N updates (0: off; benchmarks evaluate these)"},
    {"learner.keep_checkpoints", T::kInt, "3", "newest checkpoints kept on disk"},

    // --- setter learner (paper section 3.3 and appendix A defaults).
    {"setter.kind", T::kString, "flow", "flow | random | oracle | desired | goal_gan"},
    {"setter.conditioning", T::kString, "none", "what setter and judge see of the episode: none | resize4 (the env's 4x4x3 resize of the first observation, 48 floats) | resnet (a ResNet over the first observation, shared by setter and judge)"},
    {"setter.blocks", T::kInt, "3", "RealNVP blocks (each: up to 3 affine couplings)"},
    {"setter.hidden", T::kInt, "32", "hidden width of every coupling's highway networks (paper: 32 / 128 / 512)"},
    {"setter.highway_layers", T::kInt, "3", "highway layers in every coupling's scale and shift networks"},
    {"setter.feature_scale", T::kFloat, "0.1", "constant multiplying the conditioning features before the setter sees them"},
    {"setter.edge_margin", T::kFloat, "0.01", "the setter's inverse clamps goals to this fraction of the half-range inside the goal box, so goals on a bound keep a finite log-density"},
    {"setter.conditioning_channels", T::kIntList, "16,32,32", "resnet conditioning: channels per ResNet section"},
    {"setter.conditioning_blocks", T::kInt, "2", "resnet conditioning: residual blocks per section"},
    {"setter.conditioning_torso", T::kInt, "256", "resnet conditioning: width of the feature vector after the ResNet"},
    {"setter.learning_rate", T::kFloat, "0.0003", "Adam learning rate of setter, judge, critic and conditioning net (paper: 3e-4 alchemy, 2e-4 3D)"},
    {"setter.batch_size", T::kInt, "64", "episode results per setter/judge step"},
    {"setter.replay_capacity", T::kInt, "10000", "most recent episode results kept for setter/judge steps (sampled uniformly)"},
    {"setter.replay_ratio", T::kFloat, "1", "setter/judge steps per setter.batch_size newly received episode results"},
    {"setter.validity_noise", T::kFloat, "0.02", "validity noise xi ~ U(0, delta) per goal coordinate, delta as a fraction of that coordinate's range"},
    {"setter.loss_validity", T::kBool, "true", "validity loss -log p(achieved goal + xi | f) on"},
    {"setter.validity_weight", T::kFloat, "1", "weight of the validity loss in the setter loss"},
    {"setter.loss_feasibility", T::kBool, "true", "feasibility loss (J(S(z,f)) - logit f)^2 on"},
    {"setter.feasibility_weight", T::kFloat, "1", "weight of the feasibility loss in the setter loss"},
    {"setter.loss_coverage", T::kBool, "true", "coverage loss log p(S(z,f) | f) on"},
    {"setter.coverage_weight", T::kFloat, "1", "weight of the coverage loss in the setter loss"},
    {"setter.loss_desirability", T::kBool, "false", "desirability on: a Wasserstein critic against the episodes' desired-goal samples, setter loss beta * E[D(S(z,f))]"},
    {"setter.desirability_weight", T::kFloat, "1", "desirability weight beta (paper: 5 colour pairs, 1.5 alchemy)"},
    {"setter.critic_hidden", T::kIntList, "64,64,64", "desirability critic MLP hidden widths"},
    {"setter.critic_clip", T::kFloat, "0.1", "critic parameters are clipped to [-c, c] before each setter step (Lipschitz)"},
    {"setter.loss_normalization", T::kString, "none", "none (paper) | feasibility | all: divide that setter loss (or each) by max(1, running mean of its magnitude)"},
    {"setter.loss_normalization_decay", T::kFloat, "0.99", "decay of the running loss magnitudes used by setter.loss_normalization"},
    {"setter.entropy_floor_weight", T::kFloat, "0", "weight of the penalty max(0, H_min - H)^2 on the setter's entropy estimate H (0: off)"},
    {"setter.entropy_floor_gap", T::kFloat, "1", "H_min = entropy of the uniform distribution on the goal box minus this many nats"},
    {"judge.hidden", T::kInt, "64", "judge MLP hidden units per layer"},
    {"judge.layers", T::kInt, "3", "judge MLP hidden layers"},
    {"judge.feature_scale", T::kFloat, "0.000001", "constant multiplying the conditioning features before the judge sees them (paper: 1e-6 recoloured colour finding, 1e-7 alchemy)"},
    {"judge.logit_bound", T::kFloat, "0", "judge logit J = b tanh(raw / b) with this b, for the judge loss and the feasibility loss (0: unbounded, the paper)"},
    {"judge.label_smoothing", T::kFloat, "0", "judge targets success (1 - e) + e / 2 with this e (0: the paper)"},

    // --- metrics and progress.
    {"metrics.report_interval_s", T::kFloat, "5", "seconds between progress lines and metrics records"},
};

}  // namespace

std::span<const ConfigKey> ConfigSchema() { return kSchema; }

}  // namespace ssc
