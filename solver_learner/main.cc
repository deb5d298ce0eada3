// solver_learner: IMPALA / V-trace learner of the solver (see solver_learner/learner.h).
#include "common/process/process.h"
#include "solver_learner/learner.h"

int main(int argc, char** argv) {
  return ssc::process::Main(
      argc, argv,
      {"solver_learner", "solver learner: V-trace actor-critic over trajectories from DDS",
       [](ssc::Flags& f) { f.Switch("resume", "continue from the newest valid checkpoint in runs/<name>/checkpoints/solver"); }},
      [](const ssc::Config& cfg, const ssc::Flags& flags) {
        return ssc::solver::RunSolverLearner(cfg, {/*resume=*/flags.Has("resume")});
      });
}
