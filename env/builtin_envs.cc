// The builtin envs: one line each. Called by the registry on first use (see env.h on why
// this is not left to static registrars).
#include "env/alchemy/alchemy.h"
#include "env/env.h"
#include "env/location2d/location2d.h"
#include "env/trivial/trivial.h"

namespace ssc::env {

void RegisterBuiltinEnvs() {
  RegisterEnv(AlchemyRegistration());
  RegisterEnv(Location2dRegistration());
  RegisterEnv(TrivialRegistration());
}

}  // namespace ssc::env
