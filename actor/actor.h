// The actor process (the paper's solver-actor, appendix A.2): K environments stepped in lockstep with
// one batched inference of the solver net per step; one Trajectory per environment every
// actor.unroll_length steps, one EpisodeResult per finished episode; newer solver parameters
// applied between unrolls (non-blocking).
//
// Parameters at start (actor.wait_for_params, default true): the actor waits for the learner's
// first snapshot, logging "waiting for solver_learner" every actor.param_wait_report_s, so every
// trajectory it publishes carries a known policy version. With false it acts at once with its
// own initial parameters under version -1 (benchmarks of actors alone); the learner rejects
// version -1 trajectories. Once it has parameters it never blocks on the learner's parameters
// again.
//
// Flow control (actor.wait_for_credits, default true; common/dds/credits.h): before each round
// of unrolls the actor waits until the solver learner's consumption credits let it publish the
// whole round, so the learner's queue and the policy lag stay bounded at any actor count.
// Meanwhile its environments stay paused (nothing is dropped) and it keeps applying parameters;
// after actor.param_wait_report_s it logs "waiting for learner credits" and says so in its
// status. With no learner it waits instead of writing into the void, and when a learner
// (re)starts it joins with one round. The trajectory writer never waits for a reader.
#pragma once

#include <cstdint>
#include <string>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/status.h"

namespace ssc::actor {

// The actor.* keys of the act loop (actor_keys.cc); the member initializers are the defaults.
struct ActorOptions {
  int num_envs = 8;         // training environments, stepped with one batched inference
  int unroll_length = 20;   // T
  std::string goal_source = "oracle";  // a registered goal source (goal_source.h)
  double feasibility_power = 1.0;      // k of f = u^(1/k); 1: the paper's f ~ U(0,1)
  int64_t max_frames = 0;              // 0: until stopped
  double param_wait_report_s = 5.0;
  int eval_envs = 0;                   // extra envs on the fixed eval goal distribution
  int threads = 1;                     // inference compute threads
  int nice = 10;                       // CPU priority below the learners on a shared host (priority.h)
  bool wait_for_params = true;
  bool wait_for_credits = true;
  double credit_retry_s = 5.0;

  // The actor.* keys of `cfg`; a goal source that is not registered is InvalidArgument naming
  // the key and the registered sources.
  static Result<ActorOptions> FromConfig(const Config& cfg);
};

// The keys ActorOptions reads (actor_keys.cc).
const ConfigTable<ActorOptions>& ActorKeys();

// Runs until shutdown (SIGINT/SIGTERM), actor.max_frames env steps, or an error.
Status RunActor(const Config& cfg, uint32_t actor_id);

}  // namespace ssc::actor
