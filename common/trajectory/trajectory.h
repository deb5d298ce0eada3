// One unroll of T steps from one environment: what the actor records (actor/unroll.h), the
// Trajectory topic carries (common/dds/trajectory_sample.h) and the learner stacks into a batch
// (solver_learner/batch.h). IMPALA-style (paper Sec. 3, Appendix): T+1 observations and goals
// (observation T bootstraps V-trace and is observation 0 of the next unroll), T actions,
// rewards, discounts, time-limit flags and behaviour logits, T+1 episode-start flags and the
// LSTM state at the unroll's start.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string_view>

namespace ssc {

struct TrajectoryShape {
  int unroll_length = 0;                    // T
  int height = 0, width = 0, channels = 0;  // H, W, C of one uint8 HWC observation
  int num_actions = 0;                      // A
  int goal_dim = 0;                         // G
  int state_size = 0;                       // S: LSTM h then c

  size_t obs_size() const { return size_t(height) * size_t(width) * size_t(channels); }  // one frame
  size_t observations_size() const { return (steps() + 1) * obs_size(); }
  size_t steps() const { return size_t(unroll_length); }  // actions, rewards, discounts
  size_t logits_size() const { return steps() * size_t(num_actions); }
  size_t goals_size() const { return (steps() + 1) * size_t(goal_dim); }
  size_t episode_start_size() const { return steps() + 1; }
  size_t truncated_size() const { return steps(); }
  size_t initial_state_size() const { return size_t(state_size); }

  friend bool operator==(const TrajectoryShape&, const TrajectoryShape&) = default;
};

// A trajectory's content without owning it: spans over whoever holds the fields (an
// UnrollBuffer, a received sample's serialized bytes, test vectors).
struct TrajectoryView {
  TrajectoryShape shape;
  int64_t policy_version = -1;              // solver parameters the behaviour policy used
  std::span<const uint8_t> observations;    // observations_size(): [T+1, H, W, C]
  std::span<const int32_t> actions;         // T
  std::span<const float> rewards;           // T
  std::span<const float> discounts;         // T: 0 where the episode ended at that step, else 1
  std::span<const float> behaviour_logits;  // T*A
  std::span<const float> goals;             // (T+1)*G: the goal in force at each observation
  std::span<const uint8_t> episode_start;   // T+1: 1 where observation t starts an episode
  // T: 1 where the episode was cut by its step limit at step t (discount 0 there too, and
  // observation t+1 starts the next episode): the learner bootstraps such a step instead of
  // treating it as terminal (solver_learner/impala_loss.h).
  std::span<const uint8_t> truncated;
  std::span<const float> initial_state;     // S
};

// Calls f(member, name, size) for each span of TrajectoryView, in the order above: `member` is
// a pointer to the span member, `size` a pointer to the TrajectoryShape function giving its
// length. Stops at, and returns, the first non-empty string f returns ("" after all).
template <class F>
std::string_view VisitTrajectorySpans(F&& f) {
  using V = TrajectoryView;
  using S = TrajectoryShape;
  std::string_view r;
  (void)((r = f(&V::observations, "observations", &S::observations_size)).empty() &&
         (r = f(&V::actions, "actions", &S::steps)).empty() &&
         (r = f(&V::rewards, "rewards", &S::steps)).empty() &&
         (r = f(&V::discounts, "discounts", &S::steps)).empty() &&
         (r = f(&V::behaviour_logits, "behaviour_logits", &S::logits_size)).empty() &&
         (r = f(&V::goals, "goals", &S::goals_size)).empty() &&
         (r = f(&V::episode_start, "episode_start", &S::episode_start_size)).empty() &&
         (r = f(&V::truncated, "truncated", &S::truncated_size)).empty() &&
         (r = f(&V::initial_state, "initial_state", &S::initial_state_size)).empty());
  return r;
}

// The first span whose length differs from what v.shape requires; "" if none does.
inline std::string_view LengthMismatch(const TrajectoryView& v) {
  return VisitTrajectorySpans([&](auto member, const char* name, auto size) {
    return (v.*member).size() == (v.shape.*size)() ? std::string_view() : std::string_view(name);
  });
}

// "" if a and b hold the same trajectory (shape, policy version and every element, compared
// bitwise), else the first field that differs ("shape", "policy_version", or a span's name).
inline std::string_view FirstDifference(const TrajectoryView& a, const TrajectoryView& b) {
  if (a.shape != b.shape) return "shape";
  if (a.policy_version != b.policy_version) return "policy_version";
  return VisitTrajectorySpans([&](auto member, const char* name, auto) {
    const auto x = a.*member, y = b.*member;
    const bool same = x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size_bytes()) == 0);
    return same ? std::string_view() : std::string_view(name);
  });
}

// Bytes of all spans (the payload a sample carries besides its header).
inline size_t ContentBytes(const TrajectoryView& v) {
  size_t n = 0;
  VisitTrajectorySpans([&](auto member, const char*, auto) {
    n += (v.*member).size_bytes();
    return std::string_view();
  });
  return n;
}

}  // namespace ssc
