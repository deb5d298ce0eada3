// The spec side of the environment registry: what a
// process needs to know about an env without stepping it.
//
// Every env registers here, once, from its spec source file: its name, one-line doc, declared
// parameters, a spec function EnvParams -> EnvSpec, and its factory and expert (env/env.h
// explains how the last two stay out of programs that read specs only). A learner sizes its
// networks from SpecOf(name, params) and links only this target (ssc::env_spec: ssc::base, no
// OpenCV, no physics, no OpenGL). The instance side (Env, MakeEnv, experts) is env/env.h in
// ssc::env, which links this target.
//
// Registration is static: each env's spec source holds a registrar object (EnvRegistrar) at
// namespace scope. The CMake target links the archive whole (env/CMakeLists.txt) so the
// linker keeps registrars that nothing references.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/registry.h"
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

class Env;  // env/env.h, the instance side
// Defined in an env's implementation library; plain function pointers so that a registration
// in the spec library can name them through weak references (env/env.h, "One registration").
using EnvFactory = Result<std::unique_ptr<Env>> (*)(const EnvParams&);  // spec().name must be `name`
// A scripted expert: the next action for the env's current state and goal (env/experts.h).
using ExpertFunction = Result<int> (*)(const Env&);

// Everything about one env, registered once from its spec source file.
struct EnvRegistration {
  std::string name;
  std::string doc;  // one line
  std::vector<ParamSpec> params;
  SpecFunction spec;                // validates the values; spec.name must be `name`
  EnvFactory factory = nullptr;     // null where the env's implementation library is not linked
  ExpertFunction expert = nullptr;  // null: no scripted expert (or the implementation is not linked)
};

// Adds an env to the registry; a duplicate name is a programmer error (aborts).
void RegisterEnv(EnvRegistration registration);

// Registers at static initialisation: `const EnvRegistrar kEnv({kName, doc, params, spec fn,
// factory, expert});` at namespace scope in the env's spec source file.
struct EnvRegistrar {
  explicit EnvRegistrar(EnvRegistration registration) { RegisterEnv(std::move(registration)); }
};

// Sorted names of every registered env (its spec is known; env.h's RegisteredEnvs lists those
// this program can also make).
std::vector<std::string> RegisteredEnvSpecs();
// nullptr if unknown.
const EnvRegistration* FindEnv(const std::string& name);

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
