// The environment a run uses, read by name wherever an env or its spec is made (MakeEnv,
// env::SpecOf); the env validates its own parameters.
#include "common/base/config_table.h"

namespace ssc::env {
namespace {

const PlainConfigTable& EnvKeys() {
  static const PlainConfigTable table =
      PlainConfigTable("the environment (env/env_keys.cc)")
          .Key("env.name", "location2d", "registered environment name (env_view --list shows them)")
          .OpenMap("env.params", "environment parameters, validated by the env (env.params.NAME)");
  return table;
}
const ConfigRegistrar kEnvKeys(EnvKeys());

}  // namespace
}  // namespace ssc::env
