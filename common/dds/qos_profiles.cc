#include "common/dds/qos_profiles.h"

namespace ssc::dds {
namespace {

dds_duration_t Seconds(double s) { return static_cast<dds_duration_t>(s * 1e9); }

int QueueOf(Profile p, const QosLimits& l) {
  return p == Profile::kTrajectory ? l.trajectory_queue : l.episode_queue;
}

// Shared by topic, writer and reader so the requested/offered QoS always match.
void FillCommon(dds_qos_t* q, Profile p, const QosLimits& l) {
  switch (p) {
    case Profile::kTrajectory:
    case Profile::kEpisodeResult:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, Seconds(l.write_timeout_s));
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      dds_qset_resource_limits(q, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED, QueueOf(p, l));
      break;
    case Profile::kParameters:
    case Profile::kCredits:
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, Seconds(l.write_timeout_s));
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_durability_service(q, 0, DDS_HISTORY_KEEP_LAST, 1, DDS_LENGTH_UNLIMITED,
                                  DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
      break;
    case Profile::kStatus:
      dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
      dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
      break;
  }
}

}  // namespace

const char* ProfileName(Profile p) {
  switch (p) {
    case Profile::kTrajectory: return "trajectory";
    case Profile::kEpisodeResult: return "episode_result";
    case Profile::kParameters: return "parameters";
    case Profile::kStatus: return "status";
    case Profile::kCredits: return "credits";
  }
  return "?";
}

Qos TopicQos(Profile p, const QosLimits& l) {
  Qos q;
  FillCommon(q.get(), p, l);
  return q;
}

Qos WriterQos(Profile p, const QosLimits& l, WriterHistory history) {
  Qos q;
  FillCommon(q.get(), p, l);
  // Keep-all writers: a sample stays in the writer history cache until every reader has
  // acknowledged it; the WhcHigh watermark (transport XML) bounds the unacknowledged bytes.
  // An actor under flow control keeps the last `queue` samples of its instance instead: Cyclone
  // 0.10.2 deletes an overwritten sample from a KEEP_LAST writer's history even when a reader
  // has not acknowledged it (whc_default_insert prunes it), and that reader gets a GAP. With
  // KEEP_ALL, one reliable reader that stopped taking held every actor at max_blocking_time per
  // write: the solver learner kept 0.07 of its frames/s. History kind is not a requested /
  // offered QoS, so KEEP_ALL readers still match.
  if (history == WriterHistory::kKeepLastQueue) dds_qset_history(q.get(), DDS_HISTORY_KEEP_LAST, QueueOf(p, l));
  return q;
}

Qos ReaderQos(Profile p, const QosLimits& l) {
  Qos q;
  FillCommon(q.get(), p, l);
  return q;
}

Qos PartitionQos(const std::string& partition) {
  Qos q;
  dds_qset_partition1(q.get(), partition.c_str());
  return q;
}

}  // namespace ssc::dds
