// Keys of the run as a whole, read by name by the runtime every process shares: the experiment
// (run directory, DDS partition, seeds; run_dir.cc, common/process) and the progress cadence.
#include "common/base/config_table.h"

namespace ssc {
namespace {

const PlainConfigTable& RunKeys() {
  static const PlainConfigTable table =
      PlainConfigTable("the run (common/base/run_keys.cc)")
          .Key("experiment.name", "default", "experiment name: DDS partition and run directory runs/<name>/")
          .Key("experiment.seed", int64_t{1}, InRange("[0,inf]"),
               "master seed; every process derives its own streams from it")
          .Key("experiment.run_root", "runs", "parent folder of run directories")
          .Key("metrics.report_interval_s", 5.0, InRange("(0,3600]"),
               "seconds between progress lines and metrics records");
  return table;
}
const ConfigRegistrar kRunKeys(RunKeys());

}  // namespace
}  // namespace ssc
