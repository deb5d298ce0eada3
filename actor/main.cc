// actor: runs actor.num_envs environments with the solver policy and publishes trajectories
// and episode results (see actor/actor.h).
#include "actor/actor.h"
#include "common/process/process.h"

int main(int argc, char** argv) {
  return ssc::process::Main(
      argc, argv,
      {"actor", "solver actor: K environments, batched inference, trajectories over DDS",
       [](ssc::Flags& f) { f.Value("id", "0", "actor id (distinct per actor of an experiment, 0..65535)"); }},
      [](const ssc::Config& cfg, const ssc::Flags& flags) -> ssc::Status {
        ssc::Result<int64_t> id = ssc::ParseInt(flags.Get("id"));
        if (!id.ok() || *id < 0 || *id > 65535) {
          return ssc::InvalidArgument("--id must be an integer in [0, 65535], got '" + flags.Get("id") + "'");
        }
        return ssc::actor::RunActor(cfg, static_cast<uint32_t>(*id));
      });
}
