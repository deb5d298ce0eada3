// The spec side of the environment registry: what a
// process needs to know about an env without stepping it.
//
// Every env registers here its name, one-line doc, declared parameters and a spec function
// EnvParams -> EnvSpec. A learner sizes its networks from SpecOf(name, params) and links only
// this target (ssc::env_spec: ssc::base, no OpenCV, no physics, no OpenGL). The instance side
// (Env, factories, experts) is env/env.h in ssc::env, which links this target.
//
// Registration is static: each env's folder holds a registrar object (EnvSpecRegistrar) at
// namespace scope. The CMake target links the archive whole (env/CMakeLists.txt) so the
// linker keeps registrars that nothing references.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/status.h"

namespace ssc::env {

// Bounds of the goals a setter can express: goal[i] in [low[i], high[i]].
struct GoalSpace {
  int dim = 0;
  std::vector<float> low, high;

  bool operator==(const GoalSpace&) const = default;
};

// Static facts about an environment (fixed by its name and parameters).
struct EnvSpec {
  std::string name;
  int height = 0, width = 0, channels = 0;  // observation: uint8, HWC
  int num_actions = 0;
  GoalSpace goal;
  int max_steps = 0;  // step limit: the episode is truncated after this many steps

  int obs_size() const { return height * width * channels; }
  bool operator==(const EnvSpec&) const = default;
};

// The setter/judge conditioning input: the first observation resized to 4x4x3 (INTER_AREA),
// values in [0, 1], HWC order.
inline constexpr int kConditioningHeight = 4;
inline constexpr int kConditioningWidth = 4;
inline constexpr int kConditioningChannels = 3;
inline constexpr int kConditioningSize = kConditioningHeight * kConditioningWidth * kConditioningChannels;

// A declared parameter of an env ("max_steps", "epsilon", ...), with its default as text.
struct ParamSpec {
  std::string name;
  std::string default_value;
  std::string doc;
};

// The resolved parameters of one SpecOf/MakeEnv call: every declared param, given or
// defaulted. Typed getters parse strictly and check a range; errors name env, param, value
// and range. Reading an undeclared param is a programmer error.
class EnvParams {
 public:
  EnvParams(std::string env_name, std::map<std::string, std::string> values)
      : env_name_(std::move(env_name)), values_(std::move(values)) {}
  Result<int64_t> Int(const std::string& name, int64_t lo, int64_t hi) const;
  Result<double> Float(const std::string& name, double lo, double hi) const;
  Result<std::string> Str(const std::string& name) const;
  const std::string& env_name() const { return env_name_; }
  const std::map<std::string, std::string>& values() const { return values_; }

 private:
  std::string env_name_;
  std::map<std::string, std::string> values_;
};

using SpecFunction = std::function<Result<EnvSpec>(const EnvParams&)>;

struct EnvSpecRegistration {
  std::string name;
  std::string doc;  // one line
  std::vector<ParamSpec> params;
  SpecFunction spec;  // validates the values; spec.name must be `name`
};

// Adds an env's spec to the registry; a duplicate name is a programmer error (aborts).
void RegisterEnvSpec(EnvSpecRegistration registration);

// Name -> registration, behind a mutex; one per registration type, a function-local static so
// registrars in other translation units may run in any order during static initialisation.
// Shared by the spec registry here and the instance registry of env.h.
template <class Registration>
class NamedRegistry {
 public:
  static NamedRegistry& Get() {
    static NamedRegistry r;
    return r;
  }
  // False (nothing added) if the name is taken.
  bool Add(Registration registration) {
    std::lock_guard<std::mutex> lock(mu_);
    std::string name = registration.name;
    return items_.emplace(std::move(name), std::move(registration)).second;
  }
  // nullptr if unknown. Registrations are never removed, so the pointer stays valid.
  const Registration* Find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = items_.find(name);
    return it == items_.end() ? nullptr : &it->second;
  }
  std::vector<std::string> Names() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::string> names;
    for (const auto& [name, reg] : items_) names.push_back(name);
    return names;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, Registration> items_;
};

// "a, b, c" (error messages listing the registered envs or params).
std::string JoinNames(const std::vector<std::string>& names);

// Registers at static initialisation: `const EnvSpecRegistrar kSpec(MySpecRegistration());`
// at namespace scope in the env's spec source file.
struct EnvSpecRegistrar {
  explicit EnvSpecRegistrar(EnvSpecRegistration registration) { RegisterEnvSpec(std::move(registration)); }
};

// Sorted names of every env whose spec is registered.
std::vector<std::string> RegisteredEnvSpecs();
// nullptr if unknown.
const EnvSpecRegistration* FindEnvSpec(const std::string& name);

// Every declared param of `name`, given or defaulted. An unknown name is an error listing the
// registered envs; an unknown param is an error naming it and listing the valid ones. Values
// are checked by the spec function / factory, which name the param and the allowed range.
Result<EnvParams> ResolveEnvParams(const std::string& name, const std::map<std::string, std::string>& params);

// The spec of env `name` with `params`, without constructing the env; the same validation and
// error messages as MakeEnv, and equal to MakeEnv(name, params)->spec().
Result<EnvSpec> SpecOf(const std::string& name, const std::map<std::string, std::string>& params);
// "alchemy" or "alchemy(objects=3,max_steps=50)".
Result<EnvSpec> SpecOf(std::string_view spec_string);

// Splits "alchemy(objects=3, max_steps=50)" into the name and its params (spaces around names,
// keys and values are ignored). Malformed text is an error quoting it.
Result<std::pair<std::string, std::map<std::string, std::string>>> ParseEnvString(std::string_view spec_string);

}  // namespace ssc::env
