// The solver learner loop's keys: learner.* of LearnerOptions (learner.h), whose member
// initializers are the defaults; the training step's are in trainer_keys.cc.
#include "common/base/config_table.h"
#include "solver_learner/learner.h"

namespace ssc::solver {

const ConfigTable<LearnerOptions>& LearnerKeys() {
  using O = LearnerOptions;
  // learner.threads is the setter learner's too, which reads it by name.
  static const ConfigTable<O> table =
      ConfigTable<O>("the solver learner loop (solver_learner/learner_keys.cc)")
          .Field("learner.batch_size", &O::batch_size, InRange("[1,4096]"), "trajectories per update (B)")
          .Field("learner.publish_every", &O::publish_every, InRange("[1,inf]"), "publish parameters every N updates")
          .Field("learner.checkpoint_interval_s", &O::checkpoint_interval_s, InRange("(0,inf)"),
                 "seconds between checkpoints (and one at shutdown)")
          .Field("learner.max_updates", &O::max_updates, InRange("[0,inf]"),
                 "stop after this many updates (0: run until stopped)")
          .Field("learner.threads", &O::threads, InRange("[1,64]"),
                 "compute threads of each learner process (solver_learner, setter_learner)")
          .Field("learner.checkpoint_every_updates", &O::checkpoint_every_updates, InRange("[0,inf]"),
                 "also checkpoint every N updates (0: off; benchmarks evaluate these)")
          .Field("learner.update_trace", &O::update_trace,
                 "also write one JSON line per update (loss terms, gradient norm before clipping, entropy, value, "
                 "rho, lag, rewards in the batch) to runs/<name>/solver_learner.updates.jsonl: a finer look at a "
                 "transient than the metrics windows")
          .Field("learner.keep_checkpoints", &O::keep_checkpoints, InRange("[1,100000]"),
                 "newest checkpoints kept on disk")
          .Field("learner.credit_batches", &O::credit_batches, InRange("[1,1000]"),
                 "flow control: trajectories in circulation (granted to actors, not yet taken by the learner) over "
                 "all actors, in batches (x learner.batch_size; at least one actor's round): bounds the learner's "
                 "queue and so the policy lag whatever the actor count; too few starve the learner")
          .Field("learner.credit_heartbeat_s", &O::credit_heartbeat_s, InRange("(0,60]"),
                 "flow control: publish the consumption credits at least this often (they also go out after every "
                 "take that changed them); actors take a silent learner for gone after actor.credit_retry_s")
          .Field("learner.credit_expire_s", &O::credit_expire_s, InRange("(0,3600]"),
                 "flow control: an actor run not heard from for this long loses its credits (a killed actor's go "
                 "back to the others)");
  return table;
}

namespace {
const ConfigRegistrar kLearnerKeys(LearnerKeys());
}  // namespace

}  // namespace ssc::solver
