// The environment interface and registry (DESIGN.md "Environment interface").
//
// An environment is three things (OpenSpiel GameType / Game / State):
//   - an EnvSpec: static facts (observation shape, actions, goal space, step limit);
//   - a registration: name, declared parameters with defaults, a factory;
//   - an Env object holding one episode's mutable state.
// The base class Env owns step counting, truncation, the reward rule and episode bookkeeping
// behind a non-virtual public API; an environment implements only the protected Do* hooks
// (OpenSpiel ApplyAction/DoApplyAction). Hot paths write into caller buffers: no allocation
// per step.
//
// The reward rule is the same for every env: after each step the base asks the env for its
// achieved goal; reward is 1 and the episode ends iff one exists and GoalMatches(achieved,
// goal). So "reward 1 implies the achieved goal matches the goal" holds by construction, and
// the setter can relabel episodes with the same predicate.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/rng.h"
#include "common/base/status.h"

namespace ssc::env {

// Bounds of the goals a setter can express: goal[i] in [low[i], high[i]].
struct GoalSpace {
  int dim = 0;
  std::vector<float> low, high;
};

// Static facts about an environment instance (fixed after construction).
struct EnvSpec {
  std::string name;
  int height = 0, width = 0, channels = 0;  // observation: uint8, HWC
  int num_actions = 0;
  GoalSpace goal;
  int max_steps = 0;  // step limit: the episode is truncated after this many steps

  int obs_size() const { return height * width * channels; }
};

struct StepResult {
  float reward = 0.0f;     // 0 or 1
  bool done = false;       // success or step limit
  bool truncated = false;  // done because of the step limit, without success
};

// The setter/judge conditioning input: the first observation resized to 4x4x3 (INTER_AREA),
// values in [0, 1], HWC order.
inline constexpr int kConditioningHeight = 4;
inline constexpr int kConditioningWidth = 4;
inline constexpr int kConditioningChannels = 3;
inline constexpr int kConditioningSize = kConditioningHeight * kConditioningWidth * kConditioningChannels;

class Env {
 public:
  virtual ~Env() = default;
  Env(const Env&) = delete;
  Env& operator=(const Env&) = delete;

  const EnvSpec& spec() const { return spec_; }

  // Starts a new episode (new layout, new colours), deterministic in `seed`. Clears the goal.
  void Reset(uint64_t seed);
  // Sets the goal of this episode; must be called after Reset and before the first Step.
  // goal.size() must be spec().goal.dim and every value finite (checked).
  void SetGoal(std::span<const float> goal);
  // One step. Requires a goal and an episode that is not done (checked); action in
  // [0, num_actions).
  StepResult Step(int action);

  // Current observation, uint8 HWC, exactly spec().obs_size() bytes (checked).
  void Observe(std::span<uint8_t> out) const;
  // The observation right after Reset.
  void FirstObservation(std::span<uint8_t> out) const;
  // 4x4x3 INTER_AREA resize of FirstObservation, in [0, 1]; out.size() == kConditioningSize.
  void ConditioningObservation(std::span<float> out) const;

  // What the solver has achieved so far this episode, regardless of its goal (the setter's
  // validity loss uses it). Returns false when nothing counts as achieved (alchemy: nothing
  // picked up); out.size() == goal dim.
  bool AchievedGoal(std::span<float> out) const;
  // The env's success predicate on two goals (e.g. max-abs distance <= epsilon); symmetric in
  // meaning, `achieved` being what AchievedGoal returned.
  bool GoalMatches(std::span<const float> achieved, std::span<const float> goal) const;

  // Goal distributions of the current episode (call after Reset). They consume `rng` only, so
  // they are deterministic given the episode seed and the rng state.
  // Oracle: a goal an expert can achieve in this episode; false if the env cannot know.
  bool SampleValidGoal(Rng& rng, std::span<float> out) const;
  // The desired goal distribution (paper section 3.3, desirability loss).
  void SampleDesiredGoal(Rng& rng, std::span<float> out) const;
  // The fixed test distribution every condition is evaluated on.
  void SampleEvalGoal(Rng& rng, std::span<float> out) const;

  int steps() const { return steps_; }
  bool episode_done() const { return done_; }
  bool success() const { return success_; }
  bool has_goal() const { return has_goal_; }
  std::span<const float> goal() const { return goal_; }
  uint64_t episode_seed() const { return episode_seed_; }

 protected:
  explicit Env(EnvSpec spec);

  // New episode; the base has reset the step counter and will then capture the first
  // observation through DoObserve.
  virtual void DoReset(Rng& rng) = 0;
  // Applies a valid action. The base then checks success through DoAchievedGoal/DoGoalMatches
  // and the step limit.
  virtual void DoStep(int action) = 0;
  virtual void DoObserve(std::span<uint8_t> out) const = 0;
  virtual bool DoAchievedGoal(std::span<float> out) const = 0;
  virtual bool DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const = 0;
  virtual bool DoSampleValidGoal(Rng& rng, std::span<float> out) const = 0;
  virtual void DoSampleDesiredGoal(Rng& rng, std::span<float> out) const = 0;
  virtual void DoSampleEvalGoal(Rng& rng, std::span<float> out) const = 0;

 private:
  EnvSpec spec_;
  int steps_ = 0;
  bool reset_ = false;
  bool done_ = false;
  bool success_ = false;
  bool has_goal_ = false;
  uint64_t episode_seed_ = 0;
  std::vector<float> goal_;
  std::vector<float> achieved_scratch_;
  std::vector<uint8_t> first_obs_;
};

// ---------------------------------------------------------------------------------------------
// Registry.

// A declared parameter of an env ("max_steps", "epsilon", ...), with its default as text.
struct ParamSpec {
  std::string name;
  std::string default_value;
  std::string doc;
};

// The resolved parameters of one MakeEnv call: every declared param, given or defaulted.
// Typed getters parse strictly and check a range; errors name env, param, value and range.
class EnvParams {
 public:
  EnvParams(std::string env_name, std::map<std::string, std::string> values)
      : env_name_(std::move(env_name)), values_(std::move(values)) {}
  Result<int64_t> Int(const std::string& name, int64_t lo, int64_t hi) const;
  Result<double> Float(const std::string& name, double lo, double hi) const;
  Result<std::string> Str(const std::string& name) const;
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  std::string env_name_;
  std::map<std::string, std::string> values_;
};

using EnvFactory = std::function<Result<std::unique_ptr<Env>>(const EnvParams&)>;

struct EnvRegistration {
  std::string name;
  std::string doc;  // one line
  std::vector<ParamSpec> params;
  EnvFactory factory;
};

// Adds an env to the registry; a duplicate name is a programmer error (aborts).
void RegisterEnv(EnvRegistration registration);

// Creates a registered env. An unknown name is an error listing the registered envs; an
// unknown param is an error naming it and listing the valid ones; a bad value names the param.
Result<std::unique_ptr<Env>> MakeEnv(const std::string& name, const std::map<std::string, std::string>& params);
// "alchemy" or "alchemy(objects=3,max_steps=50)".
Result<std::unique_ptr<Env>> MakeEnv(std::string_view spec_string);

// Sorted names of every registered env.
std::vector<std::string> RegisteredEnvs();
// nullptr if unknown.
const EnvRegistration* FindEnv(const std::string& name);

// Robust registration: static registrars in a static library are dropped by the linker when
// nothing references their object file, so the registry calls RegisterBuiltinEnvs() (in
// builtin_envs.cc, one line per env) on first use instead. Adding an env = one folder + one
// line there.
void RegisterBuiltinEnvs();

}  // namespace ssc::env
