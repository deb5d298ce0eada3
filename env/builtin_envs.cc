// The builtin envs: one line each. Called by the registry on first use (see env.h on why
// this is not left to static registrars).
#include "env/env.h"
#include "env/trivial/trivial.h"

namespace ssc::env {

void RegisterBuiltinEnvs() {
  RegisterEnv(TrivialRegistration());
}

}  // namespace ssc::env
