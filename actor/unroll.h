// One environment's unroll of T steps, laid out exactly as the Trajectory topic carries it:
// T+1 observations and goals (the last observation of an unroll is the first of the next),
// T actions / rewards / discounts / behaviour logits, T+1 episode-start flags and the LSTM
// state at the unroll's start.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "common/dds/buffer_pool.h"

namespace ssc::actor {

struct UnrollShape {
  int unroll_length = 0;  // T
  int obs_size = 0;       // H*W*C
  int num_actions = 0;    // A
  int goal_dim = 0;       // G
  int state_size = 0;     // S
};

class UnrollBuffer {
 public:
  explicit UnrollBuffer(const UnrollShape& shape);

  const UnrollShape& shape() const { return shape_; }
  // Steps recorded so far in this unroll (0..T).
  int steps() const { return t_; }
  bool full() const { return t_ == shape_.unroll_length; }

  // Slots of time index t in [0, T]: write the observation and goal in force at t there.
  std::span<uint8_t> ObsSlot(int t);
  std::span<float> GoalSlot(int t);
  void SetEpisodeStart(int t, bool start);
  std::span<float> initial_state() { return initial_state_; }

  // Records step t = steps(): the action taken at observation t, its reward, the discount
  // (0 if the episode ended at this step, else 1) and the behaviour logits.
  void RecordStep(int action, float reward, float discount, std::span<const float> logits);

  // After publishing a full unroll: time T becomes time 0 of the next one, and
  // `state` (the LSTM state before observation T) its initial state. If the published sample
  // still holds the observation buffer, the next unroll records into another one.
  void StartNext(std::span<const float> state);

  std::span<const uint8_t> observations() const {
    return {obs_pool_.Payload(observations_), obs_pool_.bytes()};
  }
  // The observation buffer's owner and the room around the observations in it, for
  // TopicWriter::WriteShared (enough for a copy-free sample).
  std::shared_ptr<const void> observations_owner() const { return observations_; }
  size_t room_before() const { return obs_pool_.headroom(); }
  size_t room_after() const { return obs_pool_.tailroom(); }
  std::span<const float> goals() const { return goals_; }
  std::span<const int32_t> actions() const { return actions_; }
  std::span<const float> rewards() const { return rewards_; }
  std::span<const float> discounts() const { return discounts_; }
  std::span<const float> behaviour_logits() const { return logits_; }
  const std::vector<uint8_t>& episode_start() const { return episode_start_; }
  std::span<const float> initial_state_view() const { return initial_state_; }

  int64_t policy_version = -1;  // behaviour parameters used for every step of this unroll

 private:
  UnrollShape shape_;
  int t_ = 0;
  dds::BufferPool obs_pool_;
  dds::BufferPool::Buffer observations_;  // (T+1) * obs_size
  std::vector<float> goals_;           // (T+1) * G
  std::vector<int32_t> actions_;       // T
  std::vector<float> rewards_;         // T
  std::vector<float> discounts_;       // T
  std::vector<float> logits_;          // T * A
  std::vector<uint8_t> episode_start_; // T+1
  std::vector<float> initial_state_;   // S
};

}  // namespace ssc::actor
