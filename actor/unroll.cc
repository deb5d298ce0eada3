#include "actor/unroll.h"

#include <algorithm>

#include "common/base/check.h"
#include "common/dds/trajectory_sertype.h"

namespace ssc::actor {

using dds::BufferPool;

UnrollBuffer::UnrollBuffer(const TrajectoryShape& s)
    : shape_(s),
      obs_pool_(s.observations_size(), dds::kTrajectoryHeadroom, dds::TrajectoryTailroom(s)),
      goals_(s.goals_size()),
      actions_(s.steps()),
      rewards_(s.steps()),
      discounts_(s.steps()),
      truncated_(s.truncated_size()),
      logits_(s.logits_size()),
      episode_start_(s.episode_start_size()),
      initial_state_(s.initial_state_size()) {
  SSC_CHECK_GT(s.unroll_length, 0);
  SSC_CHECK_GT(s.obs_size(), 0u);
  SSC_CHECK_GT(s.num_actions, 0);
  obs_pool_.Unshare(observations_);
}

std::span<uint8_t> UnrollBuffer::ObsSlot(int t) {
  SSC_CHECK(t >= 0 && t <= shape_.unroll_length);
  const size_t n = shape_.obs_size();
  return std::span<uint8_t>(obs_pool_.Payload(observations_), obs_pool_.bytes()).subspan(static_cast<size_t>(t) * n, n);
}

std::span<float> UnrollBuffer::GoalSlot(int t) {
  SSC_CHECK(t >= 0 && t <= shape_.unroll_length);
  return std::span<float>(goals_).subspan(static_cast<size_t>(t) * shape_.goal_dim, shape_.goal_dim);
}

void UnrollBuffer::SetEpisodeStart(int t, bool start) {
  SSC_CHECK(t >= 0 && t <= shape_.unroll_length);
  episode_start_[static_cast<size_t>(t)] = start ? 1 : 0;
}

void UnrollBuffer::RecordStep(int action, float reward, float discount, bool truncated,
                              std::span<const float> logits) {
  SSC_CHECK_LT(t_, shape_.unroll_length);
  SSC_CHECK_EQ(static_cast<int>(logits.size()), shape_.num_actions);
  SSC_CHECK(!truncated || discount == 0.0f);
  actions_[static_cast<size_t>(t_)] = action;
  rewards_[static_cast<size_t>(t_)] = reward;
  discounts_[static_cast<size_t>(t_)] = discount;
  truncated_[static_cast<size_t>(t_)] = truncated ? 1 : 0;
  std::copy(logits.begin(), logits.end(), logits_.begin() + static_cast<std::ptrdiff_t>(t_) * shape_.num_actions);
  ++t_;
}

void UnrollBuffer::StartNext(std::span<const float> state) {
  SSC_CHECK(full());
  SSC_CHECK_EQ(static_cast<int>(state.size()), shape_.state_size);
  const int T = shape_.unroll_length;
  // The published sample may still be reading `last`: the next unroll records into another
  // buffer, and `last` goes back to the pool until every reader has acknowledged it.
  BufferPool::Buffer last = std::move(observations_);
  obs_pool_.Unshare(observations_);
  const size_t frame = shape_.obs_size();
  std::copy_n(obs_pool_.Payload(last) + static_cast<size_t>(T) * frame, frame, obs_pool_.Payload(observations_));
  obs_pool_.Return(std::move(last));
  std::copy_n(goals_.begin() + static_cast<std::ptrdiff_t>(T) * shape_.goal_dim, shape_.goal_dim, goals_.begin());
  episode_start_[0] = episode_start_[static_cast<size_t>(T)];
  std::copy(state.begin(), state.end(), initial_state_.begin());
  t_ = 0;
}

TrajectoryView UnrollBuffer::view() const {
  return {.shape = shape_,
          .policy_version = policy_version,
          .observations = {obs_pool_.Payload(observations_), obs_pool_.bytes()},
          .actions = actions_,
          .rewards = rewards_,
          .discounts = discounts_,
          .behaviour_logits = logits_,
          .goals = goals_,
          .episode_start = episode_start_,
          .truncated = truncated_,
          .initial_state = initial_state_};
}

}  // namespace ssc::actor
