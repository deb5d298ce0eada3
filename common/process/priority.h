// CPU priority of a process whose work is elastic (the actors) against the one that bounds the
// run's speed (the solver learner) when they share a host.
//
// With fewer cores than processes the scheduler's wake-up preemption hands the learner's core to
// whichever actor or DDS thread just woke. Measured on 2 cores, location oracle config, learner
// plus 8 actors (release build, 20 s windows): 32,561 frames/s with every thread at nice 0
// (learner 0.98 of a core, 30.2 us of it per frame; 39,495 with one actor), 37,126 with the
// actors' threads at nice 10, 38,375 at 19. The actors then run on what the learner leaves.
#pragma once

#include "common/base/status.h"

namespace ssc::process {

// Sets every thread of this process (Linux: each task of /proc/self/task, and threads started
// later inherit it from their creator) to at least `nice` (0..19). A thread already nicer keeps
// its value: lowering a nice value needs privileges. Returns the largest nice value now in force
// (`nice` or more), or an error naming the thread and the errno text.
Result<int> NiceAtLeast(int nice);

}  // namespace ssc::process
