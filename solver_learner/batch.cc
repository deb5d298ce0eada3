#include "solver_learner/batch.h"

#include <algorithm>

#include "common/base/check.h"

namespace ssc::solver {

TrajectoryBatch::TrajectoryBatch(const BatchShape& s) : shape(s) {
  const size_t T = static_cast<size_t>(s.unroll_length), B = static_cast<size_t>(s.batch_size);
  observations.resize((T + 1) * B * static_cast<size_t>(s.obs_size()));
  goals.resize((T + 1) * B * static_cast<size_t>(s.goal_dim));
  episode_start.resize((T + 1) * B);
  actions.resize(T * B);
  rewards.resize(T * B);
  discounts.resize(T * B);
  behaviour_logits.resize(T * B * static_cast<size_t>(s.num_actions));
  initial_state.resize(B * static_cast<size_t>(s.state_size));
  policy_versions.resize(B);
}

void TrajectoryBatch::SetColumn(int b, const TrajectoryView& tv) {
  const BatchShape& s = shape;
  const size_t T = static_cast<size_t>(s.unroll_length), B = static_cast<size_t>(s.batch_size);
  const size_t O = static_cast<size_t>(s.obs_size()), A = static_cast<size_t>(s.num_actions);
  const size_t G = static_cast<size_t>(s.goal_dim), S = static_cast<size_t>(s.state_size);
  SSC_CHECK(b >= 0 && static_cast<size_t>(b) < B);
  SSC_CHECK_EQ(tv.observations.size(), (T + 1) * O);
  SSC_CHECK_EQ(tv.actions.size(), T);
  SSC_CHECK_EQ(tv.rewards.size(), T);
  SSC_CHECK_EQ(tv.discounts.size(), T);
  SSC_CHECK_EQ(tv.behaviour_logits.size(), T * A);
  SSC_CHECK_EQ(tv.goals.size(), (T + 1) * G);
  SSC_CHECK_EQ(tv.episode_start.size(), T + 1);
  SSC_CHECK_EQ(tv.initial_state.size(), S);
  const size_t ub = static_cast<size_t>(b);
  for (size_t t = 0; t <= T; ++t) {
    const size_t row = t * B + ub;
    std::copy_n(tv.observations.begin() + t * O, O, observations.begin() + row * O);
    std::copy_n(tv.goals.begin() + t * G, G, goals.begin() + row * G);
    episode_start[row] = tv.episode_start[t] ? 1 : 0;
    if (t == T) break;
    actions[row] = tv.actions[t];
    rewards[row] = tv.rewards[t];
    discounts[row] = tv.discounts[t];
    std::copy_n(tv.behaviour_logits.begin() + t * A, A, behaviour_logits.begin() + row * A);
  }
  std::copy(tv.initial_state.begin(), tv.initial_state.end(), initial_state.begin() + ub * S);
  policy_versions[ub] = tv.policy_version;
}

}  // namespace ssc::solver
