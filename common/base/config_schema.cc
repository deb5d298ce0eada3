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
    {"experiment.seed", T::kInt, "1", "master seed; every process derives its own streams from it", "[0,inf]"},
    {"experiment.run_root", T::kString, "runs", "parent folder of run directories"},

    // --- transport: Cyclone DDS, configured from here (a user never edits XML).
    {"transport.domain_id", T::kInt, "0", "DDS domain id (232: the RTPS port mapping limit with the default port gains)", "[0,232]"},
    {"transport.interface", T::kString, "lo", "network interface name or address (lo for localhost)"},
    {"transport.hosts_file", T::kString, "", "file with one peer host per line (multi-host); empty: localhost only"},
    {"transport.max_participants", T::kInt, "100", "MaxAutoParticipantIndex: processes per host (119: 250 ports per domain, 2 per participant, minus the fixed ones)", "[1,119]"},
    {"transport.trajectory_queue", T::kInt, "32", "trajectory samples a reader buffers per writer before backpressure (8 makes small samples round-trip bound: 1.8k/s vs 6.4k/s at 150 kB)", "[1,100000]"},
    {"transport.episode_queue", T::kInt, "256", "episode-result samples buffered per writer before backpressure", "[1,1000000]"},
    {"transport.heartbeat_interval_s", T::kFloat, "0.01", "reliable writers' heartbeat interval (Cyclone default 0.1): acknowledgements answer heartbeats, so this bounds how long an actor waits for them", "[0.002,10]"},
    {"transport.take_coalesce_us", T::kInt, "200", "trajectory / episode readers: after waking for a sample, wait this long so one take gets the samples right behind it (0: take at once)", "[0,100000]"},
    {"transport.lease_s", T::kFloat, "10", "liveliness lease: how soon peers notice a killed process", "[0.2,3600]"},
    {"transport.write_timeout_s", T::kFloat, "5", "max_blocking_time: how long a reliable write waits for reader capacity before it counts a drop", "(0,3600]"},

    // --- env: created through the env registry.
    {"env.name", T::kString, "location2d", "registered environment name (env_view --list shows them)"},
    {"env.params", T::kOpenMap, "", "environment parameters, validated by the env (env.params.NAME)"},

    // --- solver network (paper appendix A defaults).
    {"solver.channels", T::kIntList, "16,32,32", "ResNet section channels", "[1,1024]"},
    {"solver.blocks", T::kInt, "2", "residual blocks per ResNet section", "[0,64]"},
    {"solver.torso", T::kInt, "256", "linear layer after the ResNet", "[1,65536]"},
    {"solver.goal_embed", T::kInt, "64", "linear goal embedding width", "[1,65536]"},
    {"solver.lstm", T::kInt, "256", "LSTM hidden units", "[1,65536]"},
    {"solver.policy_hidden", T::kInt, "64", "policy MLP hidden units", "[1,65536]"},
    {"solver.value_hidden", T::kInt, "128", "value MLP hidden units", "[1,65536]"},

    // --- actor.
    {"actor.num_envs", T::kInt, "8", "training environments per actor, stepped with one batched inference; their unrolls are published", "[1,4096]"},
    {"actor.unroll_length", T::kInt, "20", "steps per published trajectory (T)", "[1,10000]"},
    {"actor.goal_source", T::kString, "oracle", "where training goals come from: uniform (over the goal box), oracle (the env's valid goals), desired (the env's desired distribution)", "uniform|oracle|desired"},
    {"actor.max_frames", T::kInt, "0", "stop after this many env steps (0: run until stopped)", "[0,inf]"},
    {"actor.param_wait_report_s", T::kFloat, "5", "report 'waiting for learner' after this many seconds without parameters", "(0,3600]"},
    {"actor.eval_envs", T::kInt, "0", "extra environments per actor that run only the fixed eval goal distribution: stepped with the same policy, their unrolls are never published and their episode results (goal source eval) train nothing", "[0,4096]"},
    {"actor.threads", T::kInt, "1", "compute threads for inference", "[1,64]"},
    {"actor.max_unacked_unrolls", T::kInt, "2", "unrolls published before waiting for the learner to acknowledge them (bounds policy lag)", "[1,1000000]"},
    {"actor.wait_for_params", T::kBool, "true", "wait for the learner's first parameters before acting (false: act with own initial parameters, version -1, never trained on)"},

    // --- solver learner (IMPALA, V-trace; REFERENCE.md defaults).
    {"learner.batch_size", T::kInt, "16", "trajectories per update (B)", "[1,4096]"},
    {"learner.learning_rate", T::kFloat, "0.0002", "RMSProp learning rate", "[0,inf)"},
    {"learner.lr_anneal_updates", T::kInt, "0", "anneal the learning rate linearly to 0 over this many updates, then hold 0 (IMPALA's schedule; 0: constant)", "[0,inf]"},
    {"learner.rmsprop_decay", T::kFloat, "0.99", "RMSProp decay", "[0,1)"},
    {"learner.rmsprop_epsilon", T::kFloat, "0.01", "RMSProp epsilon", "(0,inf)"},
    {"learner.grad_clip", T::kFloat, "40", "global gradient-norm clip (0: off)", "[0,inf)"},
    {"learner.discount", T::kFloat, "0.99", "discount gamma", "[0,1]"},
    {"learner.baseline_cost", T::kFloat, "0.5", "value loss weight", "[0,inf)"},
    {"learner.entropy_cost", T::kFloat, "0.01", "entropy regulariser weight", "[0,inf)"},
    {"learner.rho_bar", T::kFloat, "1", "V-trace rho clip", "(0,inf)"},
    {"learner.c_bar", T::kFloat, "1", "V-trace c clip", "(0,inf)"},
    {"learner.pg_rho_bar", T::kFloat, "1", "policy-gradient rho clip", "(0,inf)"},
    {"learner.publish_every", T::kInt, "1", "publish parameters every N updates", "[1,inf]"},
    {"learner.checkpoint_interval_s", T::kFloat, "60", "seconds between checkpoints (and one at shutdown)", "(0,inf)"},
    {"learner.max_updates", T::kInt, "0", "stop after this many updates (0: run until stopped)", "[0,inf]"},
    {"learner.threads", T::kInt, "1", "compute threads", "[1,64]"},
    {"learner.checkpoint_every_updates", T::kInt, "0", "also checkpoint every N updates (0: off; benchmarks evaluate these)", "[0,inf]"},
    {"learner.keep_checkpoints", T::kInt, "3", "newest checkpoints kept on disk", "[1,100000]"},

    // --- setter learner (setter issue).
        {"setter.hidden", T::kInt, "32", "highway hidden size (paper: 32 / 128 / 512)"},
    {"setter.blocks", T::kInt, "3", "RealNVP blocks"},
    {"setter.learning_rate", T::kFloat, "0.0003", "Adam learning rate for setter and judge"},
    {"setter.batch_size", T::kInt, "64", "episode results per setter/judge step"},
    {"setter.validity_noise", T::kFloat, "0.02", "validity noise delta as a fraction of the goal range"},
    {"setter.loss_validity", T::kBool, "true", "validity loss on"},
    {"setter.loss_feasibility", T::kBool, "true", "feasibility loss on"},
    {"setter.loss_coverage", T::kBool, "true", "coverage loss on"},
    {"setter.loss_desirability", T::kFloat, "0", "desirability weight beta (0: off)"},
    {"setter.conditioning", T::kString, "none", "none | resnet | resize4"},
    {"judge.hidden", T::kInt, "64", "judge MLP hidden units (3 layers)"},

    // --- metrics and progress.
    {"metrics.report_interval_s", T::kFloat, "5", "seconds between progress lines and metrics records", "(0,3600]"},
};

}  // namespace

std::span<const ConfigKey> ConfigSchema() { return kSchema; }

}  // namespace ssc
