#include "solver_learner/batch.h"

#include <algorithm>
#include <string>

#include "common/base/check.h"

namespace ssc::solver {

TrajectoryBatch::TrajectoryBatch(const BatchShape& s) : shape(s) {
  const size_t B = static_cast<size_t>(s.batch_size);
  observations.resize(B * s.observations_size());
  goals.resize(B * s.goals_size());
  episode_start.resize(B * s.episode_start_size());
  actions.resize(B * s.steps());
  rewards.resize(B * s.steps());
  discounts.resize(B * s.steps());
  truncated.resize(B * s.truncated_size());
  behaviour_logits.resize(B * s.logits_size());
  initial_state.resize(B * s.initial_state_size());
  policy_versions.resize(B);
}

void TrajectoryBatch::SetColumn(int b, const TrajectoryView& tv) {
  const BatchShape& s = shape;
  const size_t T = s.steps(), B = static_cast<size_t>(s.batch_size);
  const size_t O = s.obs_size(), A = static_cast<size_t>(s.num_actions);
  const size_t G = static_cast<size_t>(s.goal_dim), S = s.initial_state_size();
  SSC_CHECK(b >= 0 && static_cast<size_t>(b) < B);
  SSC_CHECK(tv.shape == static_cast<const TrajectoryShape&>(s));
  SSC_CHECK_MSG(LengthMismatch(tv).empty(), std::string(LengthMismatch(tv)));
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
    truncated[row] = tv.truncated[t] ? 1 : 0;
    std::copy_n(tv.behaviour_logits.begin() + t * A, A, behaviour_logits.begin() + row * A);
  }
  std::copy(tv.initial_state.begin(), tv.initial_state.end(), initial_state.begin() + ub * S);
  policy_versions[ub] = tv.policy_version;
}

}  // namespace ssc::solver
