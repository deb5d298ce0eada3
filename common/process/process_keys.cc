// status.*: the heartbeat every process sends on ssc_status (common/process/process.h), read by
// name by the runtime, the monitor and the single-learner check; process.heap_trim_s: the
// runtime's periodic heap trim (common/process/heap_trim.h).
#include "common/base/config_table.h"

namespace ssc::process {
namespace {

const PlainConfigTable& ProcessKeys() {
  static const PlainConfigTable table =
      PlainConfigTable("the process runtime (common/process/process_keys.cc)")
          .Key("status.heartbeat_s", 1.0, InRange("[0.05,60]"),
               "seconds between status heartbeats: a process is shown lost after 3 without one, and a learner "
               "listens 2.5 of them for another of its role before it starts")
          .Key("process.heap_trim_s", 10.0, InRange("[0,3600]"),
               "seconds between returns of the heap's free pages to the system (malloc_trim, on the status thread; 0: "
               "never): without it glibc keeps every page the DDS samples ever used and resident memory creeps up");
  return table;
}
const ConfigRegistrar kProcessKeys(ProcessKeys());

}  // namespace
}  // namespace ssc::process
