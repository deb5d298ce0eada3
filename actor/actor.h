// The actor process (the paper's solver-actor, appendix A.2): K environments stepped in lockstep with
// one batched inference of the solver net per step; one Trajectory per environment every
// actor.unroll_length steps, one EpisodeResult per finished episode; newer solver parameters
// applied between unrolls (non-blocking).
//
// Parameters at start (actor.wait_for_params, default true): the actor waits for the learner's
// first snapshot, logging "waiting for solver_learner" every actor.param_wait_report_s, so every
// trajectory it publishes carries a known policy version. With false it acts at once with its
// own initial parameters under version -1 (benchmarks of actors alone); the learner rejects
// version -1 trajectories. Once it has parameters it never blocks on the learner again: if the
// learner goes away it keeps acting with the newest parameters it has.
#pragma once

#include <cstdint>

#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc::actor {

// Runs until shutdown (SIGINT/SIGTERM), actor.max_frames env steps, or an error.
Status RunActor(const Config& cfg, uint32_t actor_id);

}  // namespace ssc::actor
