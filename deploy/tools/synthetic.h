// Deterministic synthetic samples for dds_probe, the integration tests and the transport
// benchmark: the content is a pure function of (shape, actor, sequence/version), so a receiver
// regenerates it and compares byte for byte to prove a sample crossed intact.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include "common/dds/buffer_pool.h"
#include "common/dds/messages.h"
#include "common/dds/trajectory_sample.h"
#include "common/dds/validate.h"

namespace ssc::dds {

// Owns the trajectory a Trajectory message borrows (built by TrajectorySample, as an actor's).
// Make takes a fresh observation buffer from the pool while a sample written with
// WriteShared(msg, observations) still holds the last one.
struct SyntheticTrajectory {
  TrajectoryShape shape;
  std::vector<uint8_t> frame_pattern;  // (T+1)*H*W*C bytes of one actor, computed once
  BufferPool pool;  // with the room WriteShared needs for a copy-free sample
  BufferPool::Buffer observations;  // of the last Make; the bytes are at pool.Payload(observations)
  std::vector<int32_t> actions;
  std::vector<float> rewards, discounts, behaviour_logits, goals, initial_state;
  std::vector<uint8_t> episode_start, truncated;
  int64_t policy_version = -1;
  Trajectory msg{};

  SyntheticTrajectory(const TrajectoryShape& s, uint32_t actor_id);
  // Refills every field for `sequence` (cheap: the bulk is a copy of the actor's pattern).
  const Trajectory& Make(uint64_t run_id, uint64_t sequence, uint16_t env_index = 0);
  // The last Make's trajectory, over the buffers above.
  TrajectoryView view() const;
  size_t PayloadBytes() const { return ContentBytes(view()); }
  // The last Make's observation bytes.
  std::span<const uint8_t> frame_observations() const {
    if (!observations) return {};
    return {pool.Payload(observations), frame_pattern.size()};
  }
  // WriteShared's room around them.
  size_t room_before() const { return pool.headroom(); }
  size_t room_after() const { return pool.tailroom(); }

 private:
  uint32_t actor_id_;
};

// "" if `got` equals what SyntheticTrajectory would send for its (actor_id, sequence), else
// the first differing field.
std::string CompareSynthetic(const Trajectory& got, SyntheticTrajectory& expected);

struct SyntheticEpisode {
  EpisodeShape shape;
  std::vector<uint8_t> first_observation;
  std::vector<float> conditioning, goal, achieved_goal, desired_goal;
  EpisodeResult msg{};
  SyntheticEpisode(const EpisodeShape& s, uint32_t actor_id);
  const EpisodeResult& Make(uint64_t run_id, uint64_t sequence);

 private:
  uint32_t actor_id_;
};
std::string CompareSynthetic(const EpisodeResult& got, SyntheticEpisode& expected);

struct SyntheticParameters {
  std::string model = "probe";
  std::vector<float> blob;
  Parameters msg{};
  explicit SyntheticParameters(size_t size) : blob(size) {}
  const Parameters& Make(uint64_t learner_run_id, int64_t version, uint64_t layout_hash);
};
std::string CompareSynthetic(const Parameters& got, SyntheticParameters& expected);

// The bytes Cyclone's generated type serializes `msg` to (the wire format, encapsulation header
// first), taken from a writer and reader of one participant in a private loopback domain
// (local delivery hands the writer's serdata to the reader). `xcdr2`: the writer asks for
// XCDR2 instead of Cyclone's default XCDR1. Empty on failure. Call it while no other
// participant of `domain_id` exists in this process.
template <class Msg>
std::vector<uint8_t> GeneratedTypeBytes(const Msg& msg, dds_domainid_t domain_id, bool xcdr2 = false) {
  std::vector<uint8_t> bytes;
  const dds_entity_t domain = dds_create_domain(
      domain_id, "<General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces>"
                 "<AllowMulticast>false</AllowMulticast></General>");
  if (domain <= 0) return bytes;
  const dds_entity_t p = dds_create_participant(domain_id, nullptr, nullptr);
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  const dds_entity_t t = dds_create_topic(p, TopicTraits<Msg>::Descriptor(), "generated_bytes", q, nullptr);
  const dds_entity_t rd = dds_create_reader(p, t, q, nullptr);
  if (xcdr2) {
    const dds_data_representation_id_t rep = DDS_DATA_REPRESENTATION_XCDR2;
    dds_qset_data_representation(q, 1, &rep);
  }
  const dds_entity_t wr = dds_create_writer(p, t, q, nullptr);
  dds_delete_qos(q);
  ddsi_serdata* sd = nullptr;
  dds_sample_info_t info;
  if (p > 0 && rd > 0 && wr > 0 && dds_write(wr, &msg) == DDS_RETCODE_OK &&
      dds_takecdr(rd, &sd, 1, &info, DDS_ANY_STATE) == 1) {
    bytes.resize(ddsi_serdata_size(sd));
    ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
    ddsi_serdata_unref(sd);
  }
  dds_delete(domain);
  return bytes;
}

// FNV-1a over bytes: printed by the probe so two processes can compare what they saw.
uint64_t Fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull);

}  // namespace ssc::dds
