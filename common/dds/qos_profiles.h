// Every QoS of the system, named in one place (common/dds/README.md lists the topics).
//
//   trajectory, episode_result: reliable + KEEP_ALL, max_samples_per_instance = queue (per
//       actor, the key), so a slow reader stops acknowledging and dds_write blocks up to
//       max_blocking_time: real backpressure, bounded memory. A write that times out is
//       returned to the caller and counted as a drop.
//       An actor under flow control writes trajectories with WriterHistory::kKeepLastQueue
//       instead (KEEP_LAST queue): it never waits for a reader; the solver learner's
//       consumption credits (ssc_credits) keep what it has in flight to the learner within the
//       queue, so nothing the learner needs is overwritten, while a reader that stops taking (a
//       stuck debugging tool) only loses samples of its own.
//   credits: reliable + TRANSIENT_LOCAL + KEEP_LAST 1, unkeyed, like parameters: an actor that
//       joins gets the learner's newest credits at once.
//   parameters: reliable + TRANSIENT_LOCAL + KEEP_LAST 1 (durability service keep-last 1),
//       unkeyed: a late joiner receives the newest snapshot at once and only that one.
//   status: best effort + KEEP_LAST 1 per (role, id).
// Readers set reliability too (Cyclone readers default to best effort).
// Publisher/subscriber carry the partition "ssc." + experiment.name.
#pragma once

#include <string>

#include "common/dds/entity.h"

namespace ssc::dds {

enum class Profile { kTrajectory, kEpisodeResult, kParameters, kStatus, kCredits };
const char* ProfileName(Profile p);

struct QosLimits {
  int trajectory_queue = 32;  // transport.trajectory_queue
  int episode_queue = 256;    // transport.episode_queue
  double write_timeout_s = 5; // transport.write_timeout_s: max_blocking_time of reliable writers
  double take_coalesce_s = 2e-4;  // transport.take_coalesce_us: TopicReader::Take, see there
};

// Writer history: KEEP_ALL (backpressure), or for trajectories KEEP_LAST queue (see above).
enum class WriterHistory { kProfile, kKeepLastQueue };
Qos WriterQos(Profile profile, const QosLimits& limits, WriterHistory history = WriterHistory::kProfile);
Qos ReaderQos(Profile profile, const QosLimits& limits);
Qos TopicQos(Profile profile, const QosLimits& limits);
// Publisher / subscriber QoS: the experiment's partition.
Qos PartitionQos(const std::string& partition);

}  // namespace ssc::dds
