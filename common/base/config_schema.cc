// The config keys still to be moved into their owners' tables (config_table.h), each beside the
// options struct it fills: actor.* and the solver learner's loop keys. One
// YAML file drives all processes; this legacy list joins the registry like any other table.
// Do not add keys here: declare a new key in its component's table.
#include <vector>

#include "common/base/config_table.h"

namespace ssc {
namespace {

using T = ConfigType;

const std::vector<ConfigKey> kSchema = {
    // --- actor.
    {"actor.num_envs", T::kInt, "8", "training environments per actor, stepped with one batched inference; their unrolls are published", "[1,4096]"},
    {"actor.unroll_length", T::kInt, "20", "steps per published trajectory (T)", "[1,10000]"},
    {"actor.goal_source", T::kString, "oracle", "where training goals come from, a goal source registered in actor/ (the actor checks the name): uniform (over the goal box), oracle (the env's valid goals), setter (the newest setter from setter_learner), desired (the env's desired distribution)"},
    {"actor.feasibility_power", T::kFloat, "1", "each episode's desired feasibility f = u^(1/k), u ~ U(0,1), with this k: density k f^(k-1); 1 is the paper's f ~ U(0,1), larger k asks the setter for feasible goals more often (every f bucket keeps episodes)", "[1,100]"},
    {"actor.oracle_invalid_share", T::kFloat, "0", "goal_source=oracle, for ablations: this share of the episodes get a goal no expert reaches instead (what a setter's unreachable goals cost the solver); 0: the oracle as it is", "[0,1)"},
    {"actor.oracle_invalid_near", T::kFloat, "0", "actor.oracle_invalid_share > 0: those goals lie within this distance (goal units, per coordinate) of a valid goal, e.g. just past a wall; 0: anywhere in the invalid part of the goal box", "[0,inf)"},
    {"actor.max_frames", T::kInt, "0", "stop after this many env steps (0: run until stopped)", "[0,inf]"},
    {"actor.param_wait_report_s", T::kFloat, "5", "report 'waiting for learner' after this many seconds without parameters", "(0,3600]"},
    {"actor.eval_envs", T::kInt, "0", "extra environments per actor that run only the fixed eval goal distribution: stepped with the same policy, their unrolls are never published and their episode results (goal source eval) train nothing", "[0,4096]"},
    {"actor.threads", T::kInt, "1", "compute threads for inference", "[1,64]"},
    {"actor.max_unacked_unrolls", T::kInt, "2", "unrolls published before waiting for the learner to acknowledge them (bounds policy lag)", "[1,1000000]"},
    {"actor.wait_for_params", T::kBool, "true", "wait for the learner's first parameters before acting (false: act with own initial parameters, version -1, never trained on)"},

    // --- solver learner loop (its training step's keys are in solver_learner/trainer_keys.cc).
    {"learner.batch_size", T::kInt, "16", "trajectories per update (B)", "[1,4096]"},
    {"learner.publish_every", T::kInt, "1", "publish parameters every N updates", "[1,inf]"},
    {"learner.checkpoint_interval_s", T::kFloat, "60", "seconds between checkpoints (and one at shutdown)", "(0,inf)"},
    {"learner.max_updates", T::kInt, "0", "stop after this many updates (0: run until stopped)", "[0,inf]"},
    {"learner.threads", T::kInt, "1", "compute threads of each learner process (solver_learner, setter_learner)", "[1,64]"},
    {"learner.checkpoint_every_updates", T::kInt, "0", "also checkpoint every N updates (0: off; benchmarks evaluate these)", "[0,inf]"},
    {"learner.update_trace", T::kBool, "false", "also write one JSON line per update (loss terms, gradient norm before clipping, entropy, value, rho, lag, rewards in the batch) to runs/<name>/solver_learner.updates.jsonl: a finer look at a transient than the metrics windows"},
    {"learner.keep_checkpoints", T::kInt, "3", "newest checkpoints kept on disk", "[1,100000]"},
};

const ConfigRegistrar kLegacyKeys("the legacy list (common/base/config_schema.cc)", kSchema);

}  // namespace
}  // namespace ssc
