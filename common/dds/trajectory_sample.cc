#include "common/dds/trajectory_sample.h"

#include <limits>
#include <string>

#include "common/base/check.h"

namespace ssc::dds {
namespace {

uint16_t Dim(int v) {
  SSC_CHECK(v >= 0 && v <= std::numeric_limits<uint16_t>::max());
  return static_cast<uint16_t>(v);
}

}  // namespace

Trajectory TrajectorySample(const TrajectoryView& v, const TrajectoryHeader& h) {
  SSC_CHECK_MSG(LengthMismatch(v).empty(), std::string(LengthMismatch(v)));
  const TrajectoryShape& s = v.shape;
  Trajectory m{};
  m.actor_id = h.actor_id;
  m.env_index = h.env_index;
  m.run_id = h.run_id;
  m.sequence = h.sequence;
  m.policy_version = v.policy_version;
  m.obs_height = Dim(s.height);
  m.obs_width = Dim(s.width);
  m.obs_channels = Dim(s.channels);
  m.unroll_length = Dim(s.unroll_length);
  m.num_actions = Dim(s.num_actions);
  m.goal_dim = Dim(s.goal_dim);
  m.state_size = Dim(s.state_size);
  Borrow(m.observations, v.observations);
  Borrow(m.actions, v.actions);
  Borrow(m.rewards, v.rewards);
  Borrow(m.discounts, v.discounts);
  Borrow(m.behaviour_logits, v.behaviour_logits);
  Borrow(m.goals, v.goals);
  BorrowBools(m.episode_start, v.episode_start);
  BorrowBools(m.truncated, v.truncated);
  Borrow(m.initial_state, v.initial_state);
  m.schema = kSchemaVersion;
  return m;
}

TrajectoryShape ShapeOf(const Trajectory& t) {
  return {.unroll_length = t.unroll_length,
          .height = t.obs_height,
          .width = t.obs_width,
          .channels = t.obs_channels,
          .num_actions = t.num_actions,
          .goal_dim = t.goal_dim,
          .state_size = t.state_size};
}

TrajectoryView ViewOf(const Trajectory& t) {
  static_assert(sizeof(bool) == sizeof(uint8_t));
  const auto flags = AsSpan(t.episode_start);
  const auto cuts = AsSpan(t.truncated);
  return {.shape = ShapeOf(t),
          .policy_version = t.policy_version,
          .observations = AsSpan(t.observations),
          .actions = AsSpan(t.actions),
          .rewards = AsSpan(t.rewards),
          .discounts = AsSpan(t.discounts),
          .behaviour_logits = AsSpan(t.behaviour_logits),
          .goals = AsSpan(t.goals),
          .episode_start = {reinterpret_cast<const uint8_t*>(flags.data()), flags.size()},
          .truncated = {reinterpret_cast<const uint8_t*>(cuts.data()), cuts.size()},
          .initial_state = AsSpan(t.initial_state)};
}

}  // namespace ssc::dds
