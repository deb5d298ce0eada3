// solver_learner: IMPALA / V-trace learner of the solver (see solver_learner/learner.h).
#include "common/base/flags.h"
#include "common/base/log.h"
#include "solver_learner/learner.h"

int main(int argc, char** argv) {
  ssc::Flags flags("solver_learner", "solver learner: V-trace actor-critic over trajectories from DDS");
  flags.Switch("resume", "continue from the newest valid checkpoint in runs/<name>/checkpoints/solver");
  if (ssc::Status s = flags.Parse(argc, argv); !s.ok()) return ssc::ExitWithError("solver_learner", s);
  ssc::Result<ssc::Config> cfg = flags.LoadConfig();
  if (!cfg.ok()) return ssc::ExitWithError("solver_learner", cfg.status());
  return ssc::ExitWithError("solver_learner", ssc::solver::RunSolverLearner(*cfg, {/*resume=*/flags.Has("resume")}));
}
