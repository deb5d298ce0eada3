#include "env/env_spec.h"

#include <cmath>
#include <sstream>

#include "common/base/check.h"
#include "common/base/config.h"

namespace ssc::env {

// ---------------------------------------------------------------------------------------------
// Params.

namespace {
std::string Range(double lo, double hi) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "]";
  return os.str();
}
}  // namespace

Result<int64_t> EnvParams::Int(const std::string& name, int64_t lo, int64_t hi) const {
  auto it = values_.find(name);
  SSC_CHECK_MSG(it != values_.end(), "env '" + env_name_ + "' reads undeclared param '" + name + "'");
  auto v = ParseInt(it->second);
  if (!v.ok() || *v < lo || *v > hi) {
    return InvalidArgument("env '" + env_name_ + "' param '" + name + "': '" + it->second +
                           "' is not an integer in " + Range(static_cast<double>(lo), static_cast<double>(hi)));
  }
  return *v;
}

Result<double> EnvParams::Float(const std::string& name, double lo, double hi) const {
  auto it = values_.find(name);
  SSC_CHECK_MSG(it != values_.end(), "env '" + env_name_ + "' reads undeclared param '" + name + "'");
  auto v = ParseFloat(it->second);
  if (!v.ok() || !std::isfinite(*v) || *v < lo || *v > hi) {
    return InvalidArgument("env '" + env_name_ + "' param '" + name + "': '" + it->second +
                           "' is not a number in " + Range(lo, hi));
  }
  return *v;
}

Result<std::string> EnvParams::Str(const std::string& name) const {
  auto it = values_.find(name);
  SSC_CHECK_MSG(it != values_.end(), "env '" + env_name_ + "' reads undeclared param '" + name + "'");
  return it->second;
}

// ---------------------------------------------------------------------------------------------
// Registry.

void RegisterEnv(EnvRegistration registration) {
  SSC_CHECK_MSG(!registration.name.empty(), "env registration without a name");
  SSC_CHECK_MSG(static_cast<bool>(registration.spec),
                "env '" + registration.name + "' registered without a spec function");
  const std::string name = registration.name;
  SSC_CHECK_MSG(NamedRegistry<EnvRegistration>::Get().Add(std::move(registration)),
                "env '" + name + "' registered twice");
}

std::vector<std::string> RegisteredEnvSpecs() { return NamedRegistry<EnvRegistration>::Get().Names(); }

const EnvRegistration* FindEnv(const std::string& name) { return NamedRegistry<EnvRegistration>::Get().Find(name); }

Result<EnvParams> ResolveEnvParams(const std::string& name, const std::map<std::string, std::string>& params) {
  const EnvRegistration* reg = FindEnv(name);
  if (reg == nullptr) {
    return NotFound("unknown env '" + name + "' (registered: " + JoinNames(RegisteredEnvSpecs()) + ")");
  }
  std::map<std::string, std::string> values;
  std::vector<std::string> declared;
  for (const auto& p : reg->params) {
    values[p.name] = p.default_value;
    declared.push_back(p.name);
  }
  for (const auto& [key, value] : params) {
    if (values.count(key) == 0) {
      return InvalidArgument("env '" + name + "' has no param '" + key + "' (valid: " + JoinNames(declared) + ")");
    }
    values[key] = value;
  }
  return EnvParams(name, std::move(values));
}

Result<EnvSpec> SpecOf(const std::string& name, const std::map<std::string, std::string>& params) {
  SSC_ASSIGN_OR_RETURN(EnvParams resolved, ResolveEnvParams(name, params));
  SSC_ASSIGN_OR_RETURN(EnvSpec spec, FindEnv(name)->spec(resolved));
  SSC_CHECK_MSG(spec.name == name, "env '" + name + "' spec function returned the name '" + spec.name + "'");
  return spec;
}

Result<EnvSpec> SpecOf(std::string_view spec_string) {
  SSC_ASSIGN_OR_RETURN(auto parsed, ParseEnvString(spec_string));
  return SpecOf(parsed.first, parsed.second);
}

Result<std::pair<std::string, std::map<std::string, std::string>>> ParseEnvString(std::string_view spec_string) {
  auto trim = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  std::string_view s = trim(spec_string);
  const size_t open = s.find('(');
  std::map<std::string, std::string> params;
  if (open == std::string_view::npos) return std::make_pair(std::string(s), params);
  if (s.back() != ')') {
    return InvalidArgument("env spec '" + std::string(spec_string) + "': missing closing ')'");
  }
  std::string name(trim(s.substr(0, open)));
  std::string_view body = s.substr(open + 1, s.size() - open - 2);
  while (!trim(body).empty()) {
    const size_t comma = body.find(',');
    std::string_view item = trim(body.substr(0, comma));
    const size_t eq = item.find('=');
    if (eq == std::string_view::npos) {
      return InvalidArgument("env spec '" + std::string(spec_string) + "': '" + std::string(item) +
                             "' is not key=value");
    }
    params[std::string(trim(item.substr(0, eq)))] = std::string(trim(item.substr(eq + 1)));
    if (comma == std::string_view::npos) break;
    body.remove_prefix(comma + 1);
  }
  return std::make_pair(std::move(name), std::move(params));
}

}  // namespace ssc::env
