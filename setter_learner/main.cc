// setter_learner: trains the judge and the setter from the actors' episode results (see
// setter_learner/learner.h).
#include "common/process/process.h"
#include "setter_learner/learner.h"

int main(int argc, char** argv) {
  return ssc::process::Main(
      argc, argv,
      {"setter_learner", "setter learner: judge + RealNVP setter trained on episode results from DDS",
       [](ssc::Flags& f) { f.Switch("resume", "continue from the newest valid checkpoint in runs/<name>/checkpoints/setter"); }},
      [](const ssc::Config& cfg, const ssc::Flags& flags) {
        return ssc::setter::RunSetterLearner(cfg, {/*resume=*/flags.Has("resume")});
      });
}
