// One environment's unroll of T steps (common/trajectory/trajectory.h), recorded step by step
// in the layout the Trajectory topic carries: the actor publishes view() as it is.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/dds/buffer_pool.h"
#include "common/trajectory/trajectory.h"

namespace ssc::actor {

class UnrollBuffer {
 public:
  explicit UnrollBuffer(const TrajectoryShape& shape);

  const TrajectoryShape& shape() const { return shape_; }
  // Steps recorded so far in this unroll (0..T).
  int steps() const { return t_; }
  bool full() const { return t_ == shape_.unroll_length; }

  // Slots of time index t in [0, T]: write the observation and goal in force at t there.
  std::span<uint8_t> ObsSlot(int t);
  std::span<float> GoalSlot(int t);
  void SetEpisodeStart(int t, bool start);
  std::span<const uint8_t> episode_start() const { return episode_start_; }

  // Records step t = steps(): the action taken at observation t, its reward, the discount
  // (0 if the episode ended at this step, else 1), whether the end was the step limit cutting
  // the episode (env::StepResult::truncated; discount 0 too) and the behaviour logits.
  void RecordStep(int action, float reward, float discount, bool truncated, std::span<const float> logits);

  // After publishing a full unroll: time T becomes time 0 of the next one, and
  // `state` (the LSTM state before observation T) its initial state. If the published sample
  // still holds the observation buffer, the next unroll records into another one.
  void StartNext(std::span<const float> state);

  // The unroll (complete once full()), with policy_version: spans over this buffer, valid until
  // the next StartNext.
  TrajectoryView view() const;
  // The observation buffer's owner and the room around the observations in it, for
  // TopicWriter::WriteShared (enough for a copy-free sample).
  std::shared_ptr<const void> observations_owner() const { return observations_; }
  size_t room_before() const { return obs_pool_.headroom(); }
  size_t room_after() const { return obs_pool_.tailroom(); }

  int64_t policy_version = -1;  // behaviour parameters used for every step of this unroll

 private:
  TrajectoryShape shape_;
  int t_ = 0;
  dds::BufferPool obs_pool_;
  dds::BufferPool::Buffer observations_;  // (T+1) * H*W*C
  std::vector<float> goals_;           // (T+1) * G
  std::vector<int32_t> actions_;       // T
  std::vector<float> rewards_;         // T
  std::vector<float> discounts_;       // T
  std::vector<uint8_t> truncated_;     // T
  std::vector<float> logits_;          // T * A
  std::vector<uint8_t> episode_start_; // T+1
  std::vector<float> initial_state_;   // S
};

}  // namespace ssc::actor
