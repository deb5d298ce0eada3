#include "deploy/tools/synthetic.h"

#include <algorithm>
#include <cstring>

#include "common/dds/trajectory_sertype.h"

#include <fmt/format.h>

namespace ssc::dds {
namespace {

uint64_t Mix(uint64_t x) {  // splitmix64 finaliser
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

float Unit(uint64_t a, uint64_t b) { return float(Mix(a * 1000003u + b) >> 40) / float(1 << 24); }

template <class Seq, class Vec>
bool SameSeq(const Seq& got, const Vec& want) {
  using E = SeqElement<Seq>;
  if (got._length != want.size()) return false;
  if (want.empty()) return true;
  return std::memcmp(got._buffer, want.data(), want.size() * sizeof(E)) == 0;
}

}  // namespace

uint64_t Fnv1a(const void* data, size_t n, uint64_t h) {
  const auto* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

SyntheticTrajectory::SyntheticTrajectory(const TrajectoryShape& s, uint32_t actor_id)
    : shape(s), pool(s.observations_size(), kTrajectoryHeadroom, TrajectoryTailroom(s)), actor_id_(actor_id) {
  const size_t n = s.observations_size();
  frame_pattern.resize(n);
  uint64_t state = Mix(actor_id + 17);
  for (size_t i = 0; i < n; i += 8) {
    state = Mix(state);
    std::memcpy(frame_pattern.data() + i, &state, std::min<size_t>(8, n - i));
  }
  pool.Unshare(observations);
  if (n > 0) std::memcpy(pool.Payload(observations), frame_pattern.data(), n);
  actions.resize(s.steps());
  rewards.resize(s.steps());
  discounts.resize(s.steps());
  behaviour_logits.resize(s.logits_size());
  goals.resize(s.goals_size());
  episode_start.resize(s.episode_start_size());
  truncated.resize(s.truncated_size());
  initial_state.resize(s.initial_state_size());
}

const Trajectory& SyntheticTrajectory::Make(uint64_t run_id, uint64_t seq, uint16_t env_index) {
  const TrajectoryShape& s = shape;
  const int T = s.unroll_length;
  // The bulk stays the actor's pattern (copied once per pool buffer); stamping the sequence
  // into the first bytes makes every sample differ without a 2 MB copy per sample.
  const size_t allocated = pool.allocated();
  pool.Unshare(observations);  // the last sample may still be in flight
  uint8_t* obs = pool.Payload(observations);
  // A reused buffer already holds the pattern (only its first bytes ever change).
  if (pool.allocated() != allocated) std::memcpy(obs, frame_pattern.data(), frame_pattern.size());
  std::memcpy(obs, &seq, std::min<size_t>(sizeof seq, frame_pattern.size()));
  for (int t = 0; t < T; ++t) {
    actions[t] = s.num_actions > 0 ? int32_t((seq + t) % uint64_t(s.num_actions)) : 0;
    rewards[t] = float((seq + t) % 7 == 0);
    discounts[t] = (seq + t) % 11 == 0 ? 0.f : 1.f;
    truncated[t] = (seq + t) % 22 == 0 ? 1 : 0;  // every other episode end is a step limit
    for (int a = 0; a < s.num_actions; ++a) behaviour_logits[t * s.num_actions + a] = Unit(seq, t * 64 + a) - 0.5f;
  }
  for (size_t i = 0; i < goals.size(); ++i) goals[i] = Unit(seq + 1, i);
  for (int t = 0; t <= T; ++t) episode_start[t] = (t == 0 || (seq + t - 1) % 11 == 0) ? 1 : 0;
  for (size_t i = 0; i < initial_state.size(); ++i) initial_state[i] = Unit(seq + 2, i) * 0.1f;
  policy_version = int64_t(seq / 4);
  msg = TrajectorySample(view(), {actor_id_, env_index, run_id, seq});
  return msg;
}

TrajectoryView SyntheticTrajectory::view() const {
  return {.shape = shape,
          .policy_version = policy_version,
          .observations = frame_observations(),
          .actions = actions,
          .rewards = rewards,
          .discounts = discounts,
          .behaviour_logits = behaviour_logits,
          .goals = goals,
          .episode_start = episode_start,
          .truncated = truncated,
          .initial_state = initial_state};
}

std::string CompareSynthetic(const Trajectory& got, SyntheticTrajectory& want) {
  const Trajectory& w = want.Make(got.run_id, got.sequence, got.env_index);
  if (got.actor_id != w.actor_id) return "actor_id";
  return std::string(FirstDifference(ViewOf(got), want.view()));
}

SyntheticEpisode::SyntheticEpisode(const EpisodeShape& s, uint32_t actor_id) : shape(s), actor_id_(actor_id) {
  first_observation.resize(size_t(s.height) * s.width * s.channels);
  conditioning.resize(s.cond_size);
  goal.resize(s.goal_dim);
  achieved_goal.resize(s.goal_dim);
  desired_goal.resize(s.goal_dim);
}

const EpisodeResult& SyntheticEpisode::Make(uint64_t run_id, uint64_t seq) {
  for (size_t i = 0; i < first_observation.size(); ++i) first_observation[i] = uint8_t(Mix(seq * 7919 + i + actor_id_));
  for (size_t i = 0; i < conditioning.size(); ++i) conditioning[i] = Unit(seq + 3, i);
  for (size_t i = 0; i < goal.size(); ++i) goal[i] = Unit(seq + 4, i) * 2 - 1;
  const bool achieved = seq % 3 != 0;
  for (size_t i = 0; i < achieved_goal.size(); ++i) achieved_goal[i] = Unit(seq + 5, i);
  for (size_t i = 0; i < desired_goal.size(); ++i) desired_goal[i] = Unit(seq + 7, i);
  // With a goal box every goal lies inside it, where a validator with that box accepts it.
  if (!shape.goal_box.empty()) {
    const GoalBox& b = shape.goal_box;
    for (size_t i = 0; i < goal.size(); ++i) {
      const float lo = b.low[i], w = b.high[i] - b.low[i];
      goal[i] = lo + w * (goal[i] + 1) / 2;
      achieved_goal[i] = lo + w * achieved_goal[i];
      desired_goal[i] = lo + w * desired_goal[i];
    }
  }
  msg = EpisodeResult{};
  msg.actor_id = actor_id_;
  msg.run_id = run_id;
  msg.sequence = seq;
  msg.schema = kSchemaVersion;
  msg.obs_height = uint16_t(shape.height);
  msg.obs_width = uint16_t(shape.width);
  msg.obs_channels = uint16_t(shape.channels);
  Borrow(msg.first_observation, first_observation);
  Borrow(msg.conditioning, conditioning);
  Borrow(msg.goal, goal);
  msg.feasibility = Unit(seq, 99);
  msg.reward = float(seq % 2);
  msg.has_achieved_goal = achieved;
  if (achieved) Borrow(msg.achieved_goal, achieved_goal);
  msg.setter_version = int64_t(seq / 3);
  msg.solver_version = int64_t(seq / 2);
  msg.episode_length = shape.max_episode_length > 0 ? uint32_t(1 + seq % uint64_t(shape.max_episode_length))
                                                   : uint32_t(10 + seq % 50);
  msg.goal_source = kGoalSources[seq % std::size(kGoalSources)];
  if (seq % 2 == 0) Borrow(msg.desired_goal, desired_goal);
  msg.goal_id = msg.goal_source == kGoalGan ? 1 + seq / 3 : 0;  // a Goal GAN goal's attempts share its id
  return msg;
}

std::string CompareSynthetic(const EpisodeResult& got, SyntheticEpisode& want) {
  const EpisodeResult& w = want.Make(got.run_id, got.sequence);
  if (got.actor_id != w.actor_id) return "actor_id";
  if (got.obs_height != w.obs_height || got.obs_width != w.obs_width || got.obs_channels != w.obs_channels) return "obs shape";
  if (!SameSeq(got.first_observation, want.first_observation)) return "first_observation";
  if (!SameSeq(got.conditioning, want.conditioning)) return "conditioning";
  if (!SameSeq(got.goal, want.goal)) return "goal";
  if (got.has_achieved_goal != w.has_achieved_goal) return "has_achieved_goal";
  if (w.has_achieved_goal && !SameSeq(got.achieved_goal, want.achieved_goal)) return "achieved_goal";
  if (got.feasibility != w.feasibility || got.reward != w.reward) return "feasibility/reward";
  if (got.setter_version != w.setter_version || got.solver_version != w.solver_version) return "versions";
  if (got.episode_length != w.episode_length || got.goal_source != w.goal_source) return "scalars";
  if (got.goal_id != w.goal_id) return "goal_id";
  if (got.desired_goal._length != w.desired_goal._length ||
      (w.desired_goal._length != 0 && !SameSeq(got.desired_goal, want.desired_goal))) {
    return "desired_goal";
  }
  return "";
}

const Parameters& SyntheticParameters::Make(uint64_t learner_run_id, int64_t version, uint64_t layout_hash) {
  for (size_t i = 0; i < blob.size(); ++i) blob[i] = float((i * 2654435761ull + uint64_t(version)) % 1000) * 1e-3f;
  msg = Parameters{};
  msg.learner_run_id = learner_run_id;
  msg.version = version;
  msg.schema = kSchemaVersion;
  msg.layout_hash = layout_hash;
  Borrow(msg.model, model);
  Borrow(msg.blob, blob);
  return msg;
}

std::string CompareSynthetic(const Parameters& got, SyntheticParameters& want) {
  const Parameters& w = want.Make(got.learner_run_id, got.version, got.layout_hash);
  if (!got.model || std::string(got.model) != w.model) return "model";
  if (!SameSeq(got.blob, want.blob)) return "blob";
  return "";
}

}  // namespace ssc::dds
