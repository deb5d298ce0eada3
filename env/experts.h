// Scripted experts for tests and the viewer: the next action of a shortest plan to the current
// goal, recomputed from the current state at every call (so they are stateless).
//  - alchemy: among subsets of the floor objects whose combination (with what is carried)
//    matches the goal, the one collectable in the fewest steps without touching any other
//    object (BFS distances + Held-Karp ordering); walks the first leg of that plan.
//  - location2d, trivial: BFS shortest path to the goal cell; on the goal cell before any
//    step, a move into a wall if there is one (a no-op that scores), otherwise a step away.
#pragma once

#include "common/base/status.h"
#include "env/env.h"

namespace ssc::env {

// True if ExpertAction knows this env.
bool HasExpert(const Env& env);

// The expert's next action. NotFound: no expert for this env; FailedPrecondition: the goal
// cannot be reached from the current state within the remaining steps.
Result<int> ExpertAction(const Env& env);

}  // namespace ssc::env
