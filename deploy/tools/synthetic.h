// Deterministic synthetic samples for dds_probe, the integration tests and the transport
// benchmark: the content is a pure function of (shape, actor, sequence/version), so a receiver
// regenerates it and compares byte for byte to prove a sample crossed intact.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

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

// FNV-1a over bytes: printed by the probe so two processes can compare what they saw.
uint64_t Fnv1a(const void* data, size_t n, uint64_t h = 1469598103934665603ull);

}  // namespace ssc::dds
