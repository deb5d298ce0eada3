#include "env/experts.h"

#include <cmath>

#include "common/base/check.h"
#include "env/alchemy/alchemy.h"
#include "env/location2d/location2d.h"
#include "env/trivial/trivial.h"

namespace ssc::env {
namespace {

Result<int> AlchemyAction(const AlchemyEnv& env) {
  const int budget = env.spec().max_steps - env.steps();
  const uint32_t all = (1u << env.num_objects()) - 1;
  const uint32_t floor_mask = all & ~env.picked_mask();
  int best_steps = budget + 1;
  uint32_t best_mask = 0;
  for (uint32_t m = 1; m <= all; ++m) {
    if ((m & ~floor_mask) != 0) continue;
    const AlchemyEnv::Object result = env.Combine(m | env.picked_mask());
    if (!env.GoalMatches(result, env.goal())) continue;
    const int steps = env.CollectSteps(m);
    if (steps >= 0 && steps < best_steps) best_steps = steps, best_mask = m;
  }
  if (best_mask == 0) {
    return FailedPrecondition("alchemy expert: no collectable subset of the floor objects matches the goal");
  }
  return env.CollectFirstAction(best_mask);
}

// Shared by the grid envs: on the goal cell, prefer a no-op move into a wall.
template <typename IsFree>
int StayOrLeave(int x, int y, const int (&dx)[4], const int (&dy)[4], IsFree is_free) {
  for (int a = 0; a < 4; ++a)
    if (!is_free(x + dx[a], y + dy[a])) return a;
  return 0;
}

Result<int> LocationAction(const Location2dEnv& env) {
  const int gx = static_cast<int>(std::floor(env.goal()[0]));
  const int gy = static_cast<int>(std::floor(env.goal()[1]));
  if (!env.InRoom(gx, gy)) return FailedPrecondition("location2d expert: the goal is outside the room");
  if (gx == env.agent_x() && gy == env.agent_y()) {
    static constexpr int kDx[4] = {0, 0, -1, 1};
    static constexpr int kDy[4] = {1, -1, 0, 0};
    return StayOrLeave(gx, gy, kDx, kDy, [&](int x, int y) { return env.InRoom(x, y); });
  }
  const int d = env.DistanceTo(gx, gy);
  if (d < 0 || d > env.spec().max_steps - env.steps()) {
    return FailedPrecondition("location2d expert: the goal cell is too far for the remaining steps");
  }
  return env.FirstActionTo(gx, gy);
}

Result<int> TrivialAction(const TrivialEnv& env) {
  const int goal = static_cast<int>(std::lround(env.goal()[0]));
  if (goal < 0 || goal >= env.size()) return FailedPrecondition("trivial expert: the goal is outside the corridor");
  const int pos = env.position();
  if (goal == pos) return pos == 0 ? 0 : (pos == env.size() - 1 ? 1 : 0);
  if (std::abs(goal - pos) > env.spec().max_steps - env.steps()) {
    return FailedPrecondition("trivial expert: the goal is too far for the remaining steps");
  }
  return goal < pos ? 0 : 1;
}

}  // namespace

bool HasExpert(const Env& env) {
  return dynamic_cast<const AlchemyEnv*>(&env) != nullptr || dynamic_cast<const Location2dEnv*>(&env) != nullptr ||
         dynamic_cast<const TrivialEnv*>(&env) != nullptr;
}

Result<int> ExpertAction(const Env& env) {
  SSC_CHECK_MSG(env.has_goal(), "ExpertAction without a goal");
  SSC_CHECK_MSG(!env.episode_done(), "ExpertAction after the episode ended");
  if (auto* a = dynamic_cast<const AlchemyEnv*>(&env)) return AlchemyAction(*a);
  if (auto* l = dynamic_cast<const Location2dEnv*>(&env)) return LocationAction(*l);
  if (auto* t = dynamic_cast<const TrivialEnv*>(&env)) return TrivialAction(*t);
  return NotFound("no scripted expert for env '" + env.spec().name + "'");
}

}  // namespace ssc::env
