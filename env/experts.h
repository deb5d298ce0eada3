// Scripted experts for tests and the viewer: the next action of a shortest plan to the current
// goal, recomputed from the current state at every call (so they are stateless). Each env
// names its own expert, if it has one, in its registration (EnvRegistration::expert, in the
// env's folder); these functions look it up by the env's name.
#pragma once

#include "common/base/status.h"
#include "env/env.h"

namespace ssc::env {

// True if the env's registration carries an expert.
bool HasExpert(const Env& env);

// The expert's next action. NotFound: no expert for this env; FailedPrecondition: the goal
// cannot be reached from the current state within the remaining steps.
Result<int> ExpertAction(const Env& env);

}  // namespace ssc::env
