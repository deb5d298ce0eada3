// The environment interface and registry.
//
// An environment is three things (OpenSpiel GameType / Game / State):
//   - an EnvSpec: static facts (observation shape, actions, goal space, step limit), known from
//     the name and params alone (env/env_spec.h, SpecOf);
//   - one registration: name, declared parameters with defaults, a spec function, a factory and
//     an optional scripted expert (env_spec.h, EnvRegistration; how it is linked: below);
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
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/check.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "env/env_spec.h"

namespace ssc::env {

struct StepResult {
  float reward = 0.0f;     // 0 or 1
  bool done = false;       // success or step limit
  bool truncated = false;  // done because of the step limit, without success
};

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
  // Whether an expert could achieve `goal` from the current state within the remaining steps
  // (the oracle's support: what a setter goal should be); nullopt if the env cannot know.
  std::optional<bool> IsValidGoal(std::span<const float> goal) const;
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
  virtual std::optional<bool> DoIsValidGoal(std::span<const float> goal) const = 0;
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
// One registration per env.
//
// An env registers once, with one EnvRegistrar statement in its spec source file
// (env/<name>/<name>_spec.cc, library ssc::env_spec) carrying its name, doc, params, spec
// function, factory and expert (env_spec.h, EnvRegistration). Learners link only the spec
// library, and must never link an env's implementation: a 3D env's factory pulls in Bullet
// and OSMesa. So the spec file names the factory and the expert, defined in the env's
// implementation file (env/<name>/<name>.cc, library ssc_env_<name>), through weak
// declarations:
//
//   [[gnu::weak]] Result<std::unique_ptr<Env>> MakeLocation2dEnv(const EnvParams& params);
//   [[gnu::weak]] Result<int> Location2dExpert(const Env& env);
//   const EnvRegistrar kLocation2d({kName, doc, params, spec, &MakeLocation2dEnv, &Location2dExpert});
//
// A weak reference does not make the linker look for a definition: in a program that links
// ssc::env (whose env libraries are whole-archived, env/CMakeLists.txt) it binds to the
// definition, in one that links only ssc::env_spec it resolves to null, and MakeEnv says
// "env 'x' is not linked into this binary (learners read specs only)". The alternative of two
// registrations keyed by one name (the spec here, the factory from the implementation file)
// let the halves drift apart (a renamed env, a factory without a spec); with this one, name,
// spec and factory cannot disagree, and the only check left - that a program linking ssc::env
// resolved every factory - is the conformance test's (tests/unit/env: every registered spec is
// makeable there). Weak symbols are a GCC/Clang ELF feature; this code base builds with
// nothing else. The spec file must declare the functions with exactly the signatures the
// implementation file defines (in namespace ssc::env, external linkage); a mismatch leaves
// the factory null, which that test reports.

// The env as its concrete type, for an expert written against it; the cast is checked (an env
// of another type under the same name is a programmer error).
template <typename E>
const E& EnvAs(const Env& env) {
  const E* typed = dynamic_cast<const E*>(&env);
  SSC_CHECK_MSG(typed != nullptr, "env '" + env.spec().name + "' is not of the type its registration expects");
  return *typed;
}

// Creates a registered env. The params are resolved as SpecOf does (same errors: unknown env
// lists the registered ones, unknown param names it, bad value names param and range). An env
// whose implementation this program does not link is a NotFound error naming it.
Result<std::unique_ptr<Env>> MakeEnv(const std::string& name, const std::map<std::string, std::string>& params);
// "alchemy" or "alchemy(objects=3,max_steps=50)".
Result<std::unique_ptr<Env>> MakeEnv(std::string_view spec_string);

// Sorted names of every env this program can make (its factory is linked).
std::vector<std::string> RegisteredEnvs();

}  // namespace ssc::env
