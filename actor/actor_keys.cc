// The actor's keys: actor.* of ActorOptions (actor.h) and of the oracle goal source's
// OracleInvalidMix (oracle_goal_source.h), whose member initializers are the defaults.
#include "actor/actor.h"
#include "actor/oracle_goal_source.h"
#include "common/base/config_table.h"

namespace ssc::actor {

const ConfigTable<ActorOptions>& ActorKeys() {
  using O = ActorOptions;
  // actor.goal_source lists no choices. Choices(&RegisteredGoalSources) would make this table,
  // which every executable links (ssc::config_tables), reference actor/goal_source.cc; and in a
  // process that does not whole-link the sources' own files (the learners, the tools) the
  // registry is empty, so every name would be refused: the learners would have to link the
  // actor's goal sources (and through them env and the setter's model), which the module DAG
  // forbids. The actor checks the name instead (ActorOptions::FromConfig, actor.cc) before it
  // joins DDS, with the same error: the key and the registered sources.
  static const ConfigTable<O> table =
      ConfigTable<O>("the actor (actor/actor_keys.cc)")
          .Field("actor.num_envs", &O::num_envs, InRange("[1,4096]"),
                 "training environments per actor, stepped with one batched inference; their unrolls are published")
          .Field("actor.unroll_length", &O::unroll_length, InRange("[1,10000]"), "steps per published trajectory (T)")
          .Field("actor.goal_source", &O::goal_source,
                 "where training goals come from, a goal source registered in actor/ (the actor checks the name): "
                 "uniform (over the goal box), oracle (the env's valid goals), setter (the newest setter from "
                 "setter_learner), desired (the env's desired distribution), goal_gan (the newest Goal GAN generator "
                 "from setter_learner with setter.algorithm goal_gan, and a goal memory)")
          .Field("actor.feasibility_power", &O::feasibility_power, InRange("[1,100]"),
                 "each episode's desired feasibility f = u^(1/k), u ~ U(0,1), with this k: density k f^(k-1); 1 is "
                 "the paper's f ~ U(0,1), larger k asks the setter for feasible goals more often (every f bucket "
                 "keeps episodes)")
          .Field("actor.max_frames", &O::max_frames, InRange("[0,inf]"),
                 "stop after this many env steps (0: run until stopped)")
          .Field("actor.param_wait_report_s", &O::param_wait_report_s, InRange("(0,3600]"),
                 "report 'waiting for learner' after this many seconds without parameters")
          .Field("actor.eval_envs", &O::eval_envs, InRange("[0,4096]"),
                 "extra environments per actor that run only the fixed eval goal distribution: stepped with the "
                 "same policy, their unrolls are never published and their episode results (goal source eval) "
                 "train nothing")
          .Field("actor.threads", &O::threads, InRange("[1,64]"), "compute threads for inference")
          .Field("actor.nice", &O::nice, InRange("[0,19]"),
                 "the actor's threads run at least this nice: on a host shared with the solver learner the learner "
                 "keeps its core and the actors act on the rest (on 2 cores with 8 actors: 37,126 frames/s at 10, "
                 "32,561 at 0); 0 leaves the priority as launched")
          .Field("actor.wait_for_params", &O::wait_for_params,
                 "wait for the learner's first parameters before acting (false: act with own initial parameters, "
                 "version -1, never trained on)")
          .Field("actor.wait_for_credits", &O::wait_for_credits,
                 "flow control: act a round of unrolls only when the solver learner's consumption credits let it "
                 "be published (bounds the policy lag; with no learner the actor waits); false: publish without "
                 "(benchmarks of actors alone)")
          .Field("actor.credit_retry_s", &O::credit_retry_s, InRange("(0,3600]"),
                 "flow control: a learner that published no credits for this long is gone (the actor waits for the "
                 "next); an actor the learner has not listed this long after its first round sends another round");
  return table;
}

const ConfigTable<OracleInvalidMix>& OracleInvalidMixKeys() {
  using M = OracleInvalidMix;
  static const ConfigTable<M> table =
      ConfigTable<M>("the oracle goal source (actor/actor_keys.cc)")
          .Field("actor.oracle_invalid_share", &M::share, InRange("[0,1)"),
                 "goal_source=oracle, for ablations: this share of the episodes get a goal no expert reaches "
                 "instead (what a setter's unreachable goals cost the solver); 0: the oracle as it is")
          .Field("actor.oracle_invalid_near", &M::near, InRange("[0,inf)"),
                 "actor.oracle_invalid_share > 0: those goals lie within this distance (goal units, per "
                 "coordinate) of a valid goal, e.g. just past a wall; 0: anywhere in the invalid part of the goal "
                 "box")
          .Field("actor.oracle_uniform_share", &M::uniform_share, InRange("[0,1)"),
                 "goal_source=oracle: this share of the episodes get a goal uniform over the goal box instead "
                 "(drawn before the invalid share; on an env whose eval goals are uniform, what of them is "
                 "reachable is trained on); 0: the oracle as it is");
  return table;
}

namespace {
const ConfigRegistrar kActorKeys(ActorKeys());
const ConfigRegistrar kOracleKeys(OracleInvalidMixKeys());
}  // namespace

}  // namespace ssc::actor
