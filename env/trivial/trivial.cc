#include "env/trivial/trivial.h"

#include <cmath>
#include <cstring>

namespace ssc::env {
namespace {
constexpr uint8_t kFloor = 96;
constexpr uint8_t kAgent = 255;
}  // namespace

TrivialEnv::TrivialEnv(const TrivialConfig& config) : Env(config.Spec()), size_(config.size) {}

void TrivialEnv::DoReset(Rng& rng) { pos_ = static_cast<int>(rng.UniformInt(size_)); }

void TrivialEnv::DoStep(int action) {
  if (action == 0 && pos_ > 0) --pos_;
  if (action == 1 && pos_ < size_ - 1) ++pos_;
}

void TrivialEnv::DoObserve(std::span<uint8_t> out) const {
  std::memset(out.data(), kFloor, out.size());
  std::memset(out.data() + 3 * pos_, kAgent, 3);
}

bool TrivialEnv::DoAchievedGoal(std::span<float> out) const {
  out[0] = static_cast<float>(pos_);
  return true;
}

bool TrivialEnv::DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  return std::fabs(achieved[0] - goal[0]) <= 0.5f;
}

bool TrivialEnv::DoSampleValidGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(rng.UniformInt(size_));
  return true;
}

// Valid: within 0.5 of a cell (GoalMatches), every cell being reachable.
std::optional<bool> TrivialEnv::DoIsValidGoal(std::span<const float> goal) const {
  return goal[0] >= -0.5f && goal[0] <= static_cast<float>(size_) - 0.5f;
}

// Desired: the far end of the corridor.
void TrivialEnv::DoSampleDesiredGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(size_ - 1);
}

// Eval: uniform over cells.
void TrivialEnv::DoSampleEvalGoal(Rng& rng, std::span<float> out) const {
  out[0] = static_cast<float>(rng.UniformInt(size_));
}

namespace {

// The scripted expert (env/experts.h): walk to the goal cell; on it before any step, a move
// into an end if the agent stands on one (a no-op that scores), otherwise a step away.
Result<int> TrivialExpertAction(const TrivialEnv& env) {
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

// The factory and expert named by the registration in trivial_spec.cc (weak references there:
// env/env.h, "One registration per env").
Result<std::unique_ptr<Env>> MakeTrivialEnv(const EnvParams& params) {
  SSC_ASSIGN_OR_RETURN(TrivialConfig config, TrivialConfig::FromParams(params));
  return std::unique_ptr<Env>(new TrivialEnv(config));
}

Result<int> TrivialExpert(const Env& env) { return TrivialExpertAction(EnvAs<TrivialEnv>(env)); }

}  // namespace ssc::env
