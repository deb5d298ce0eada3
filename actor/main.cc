// actor: runs actor.num_envs environments with the solver policy and publishes trajectories
// and episode results (see actor/actor.h).
#include "actor/actor.h"
#include "common/base/flags.h"

int main(int argc, char** argv) {
  ssc::Flags flags("actor", "solver actor: K environments, batched inference, trajectories over DDS");
  flags.Value("id", "0", "actor id (distinct per actor of an experiment, 0..65535)");
  if (ssc::Status s = flags.Parse(argc, argv); !s.ok()) return ssc::ExitWithError("actor", s);
  ssc::Result<ssc::Config> cfg = flags.LoadConfig();
  if (!cfg.ok()) return ssc::ExitWithError("actor", cfg.status());
  ssc::Result<int64_t> id = ssc::ParseInt(flags.Get("id"));
  if (!id.ok() || *id < 0 || *id > 65535) {
    return ssc::ExitWithError("actor", ssc::InvalidArgument("--id must be an integer in [0, 65535], got '" + flags.Get("id") + "'"));
  }
  return ssc::ExitWithError("actor", ssc::actor::RunActor(*cfg, static_cast<uint32_t>(*id)));
}
