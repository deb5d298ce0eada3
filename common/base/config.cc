#include "common/base/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

#include "common/base/check.h"

namespace ssc {
namespace {

std::string_view TypeName(ConfigType t) {
  switch (t) {
    case ConfigType::kInt: return "integer";
    case ConfigType::kFloat: return "number";
    case ConfigType::kBool: return "boolean";
    case ConfigType::kString: return "string";
    case ConfigType::kIntList: return "list of integers";
    case ConfigType::kFloatList: return "list of numbers";
    case ConfigType::kOpenMap: return "map";
  }
  return "?";
}

std::vector<std::string_view> SplitList(std::string_view s) {
  std::vector<std::string_view> out;
  if (s.empty()) return out;
  size_t start = 0;
  while (true) {
    size_t comma = s.find(',', start);
    std::string_view part = s.substr(start, comma == std::string_view::npos ? s.npos : comma - start);
    while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
    while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
    out.push_back(part);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

Status CheckType(const ConfigKey& spec, const std::string& key, const std::string& value) {
  auto bad = [&] {
    return InvalidArgument("config key '" + key + "': '" + value + "' is not a " +
                           std::string(TypeName(spec.type)));
  };
  switch (spec.type) {
    case ConfigType::kInt: if (!ParseInt(value).ok()) return bad(); break;
    case ConfigType::kFloat: if (!ParseFloat(value).ok()) return bad(); break;
    case ConfigType::kBool: if (!ParseBool(value).ok()) return bad(); break;
    case ConfigType::kString: case ConfigType::kOpenMap: break;
    case ConfigType::kIntList:
      for (auto p : SplitList(value)) if (!ParseInt(p).ok()) return bad();
      break;
    case ConfigType::kFloatList:
      for (auto p : SplitList(value)) if (!ParseFloat(p).ok()) return bad();
      break;
  }
  return Status::Ok();
}

// "[lo,hi]" with '(' / ')' for open ends; false if `c` is not a range.
struct Range {
  double lo = 0, hi = 0;
  bool lo_open = false, hi_open = false;
};
bool ParseRange(std::string_view c, Range& r) {
  if (c.size() < 5 || (c.front() != '[' && c.front() != '(') || (c.back() != ']' && c.back() != ')')) return false;
  const auto comma = c.find(',');
  if (comma == std::string_view::npos) return false;
  auto bound = [](std::string_view t, double& out) {
    if (t == "inf") { out = std::numeric_limits<double>::infinity(); return true; }
    if (t == "-inf") { out = -std::numeric_limits<double>::infinity(); return true; }
    Result<double> v = ParseFloat(t);
    if (!v.ok()) return false;
    out = *v;
    return true;
  };
  r.lo_open = c.front() == '(';
  r.hi_open = c.back() == ')';
  return bound(c.substr(1, comma - 1), r.lo) && bound(c.substr(comma + 1, c.size() - comma - 2), r.hi);
}

Status Flatten(const YAML::Node& node, const std::string& prefix, std::vector<std::pair<std::string, std::string>>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string k = kv.first.as<std::string>();
      SSC_RETURN_IF_ERROR(Flatten(kv.second, prefix.empty() ? k : prefix + "." + k, out));
    }
    return Status::Ok();
  }
  if (prefix.empty()) return InvalidArgument("config must be a YAML map at the top level");
  if (node.IsSequence()) {
    std::string joined;
    for (size_t i = 0; i < node.size(); ++i) {
      if (!node[i].IsScalar()) return InvalidArgument("config key '" + prefix + "': lists may hold only scalars");
      if (i) joined += ",";
      joined += node[i].as<std::string>();
    }
    out.emplace_back(prefix, joined);
    return Status::Ok();
  }
  if (node.IsNull()) {
    out.emplace_back(prefix, "");
    return Status::Ok();
  }
  out.emplace_back(prefix, node.as<std::string>());
  return Status::Ok();
}

}  // namespace

Result<int64_t> ParseInt(std::string_view s) {
  int64_t v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || p != s.data() + s.size()) return InvalidArgument("not an integer: '" + std::string(s) + "'");
  return v;
}

Result<double> ParseFloat(std::string_view s) {
  std::string str(s);
  if (str.empty()) return InvalidArgument("not a number: ''");
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(str.c_str(), &end);
  if (errno != 0 || end != str.c_str() + str.size() || !std::isfinite(v)) return InvalidArgument("not a finite number: '" + str + "'");
  return v;
}

Result<bool> ParseBool(std::string_view s) {
  if (s == "true" || s == "True" || s == "1" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "0" || s == "no" || s == "off") return false;
  return InvalidArgument("not a boolean: '" + std::string(s) + "'");
}

Status CheckConstraint(const ConfigKey& spec, std::string_view value) {
  if (spec.choices) {
    SSC_CHECK_MSG(spec.type == ConfigType::kString, "choices on a key that is not a string: " + spec.key);
    const std::vector<std::string> allowed = spec.choices();
    if (std::find(allowed.begin(), allowed.end(), value) != allowed.end()) return Status::Ok();
    std::string listed;
    for (const std::string& a : allowed) {
      if (!listed.empty()) listed += '|';
      listed += a;
    }
    return InvalidArgument("config key '" + spec.key + "': '" + std::string(value) + "' is not one of " + listed);
  }
  const std::string_view c = spec.constraint;
  if (c.empty()) return Status::Ok();
  auto fail = [&](std::string_view what) {
    return InvalidArgument("config key '" + spec.key + "': '" + std::string(value) + "' " + std::string(what) + " " +
                           std::string(c));
  };
  switch (spec.type) {
    case ConfigType::kInt:
    case ConfigType::kFloat:
    case ConfigType::kIntList:
    case ConfigType::kFloatList: {
      Range r;
      SSC_CHECK_MSG(ParseRange(c, r), "bad range constraint for " + spec.key + ": " + std::string(c));
      for (auto part : SplitList(value)) {
        const double v = *ParseFloat(part);
        const bool ok = (r.lo_open ? v > r.lo : v >= r.lo) && (r.hi_open ? v < r.hi : v <= r.hi);
        if (!ok) return fail("is outside");
      }
      return Status::Ok();
    }
    case ConfigType::kString: {
      size_t start = 0;
      while (true) {
        const size_t bar = c.find('|', start);
        if (c.substr(start, bar == std::string_view::npos ? c.npos : bar - start) == value) return Status::Ok();
        if (bar == std::string_view::npos) break;
        start = bar + 1;
      }
      return fail("is not one of");
    }
    case ConfigType::kBool:
    case ConfigType::kOpenMap:
      break;
  }
  SSC_CHECK_MSG(false, "constraint on a key of a type that takes none: " + spec.key);
  return Status::Ok();
}

ConfigRegistry& ConfigRegistry::Global() {
  static ConfigRegistry registry;
  return registry;
}

void ConfigRegistry::Add(std::string_view owner, const std::vector<ConfigKey>& keys) {
  for (const ConfigKey& k : keys) {
    SSC_CHECK_MSG(!k.key.empty(), "a config key without a name in " + std::string(owner));
    if (auto it = index_.find(k.key); it != index_.end()) {
      conflicts_.push_back("config key '" + k.key + "' is declared twice: by " + it->second->owner + " and by " +
                           std::string(owner));
      continue;
    }
    keys_.push_back(k);
    keys_.back().owner = std::string(owner);
    index_.emplace(k.key, &keys_.back());
  }
}

Status ConfigRegistry::status() const {
  if (conflicts_.empty()) return Status::Ok();
  return Internal(conflicts_.front());
}

const ConfigKey* ConfigRegistry::Find(std::string_view key) const {
  auto it = index_.find(key);
  return it == index_.end() ? nullptr : it->second;
}

const ConfigKey* ConfigRegistry::FindOpenMapOwner(std::string_view key) const {
  // Open maps are few (env.params): a scan over the dotted prefixes of `key` is enough.
  for (size_t dot = key.rfind('.'); dot != std::string_view::npos && dot > 0; dot = key.rfind('.', dot - 1)) {
    const ConfigKey* k = Find(key.substr(0, dot));
    if (k != nullptr && k->type == ConfigType::kOpenMap) return k;
  }
  return nullptr;
}

const std::deque<ConfigKey>& ConfigSchema() { return ConfigRegistry::Global().keys(); }

Config::Config() : Config(ConfigRegistry::Global()) {}

Config::Config(const ConfigRegistry& registry) : registry_(&registry) {
  const Status s = registry.status();
  SSC_CHECK_MSG(s.ok(), s.message());
  for (const auto& k : registry.keys()) {
    if (k.type != ConfigType::kOpenMap) values_.emplace(k.key, k.default_value);
  }
}

Status Config::Set(const std::string& key, const std::string& value) {
  if (const ConfigKey* spec = registry_->Find(key)) {
    if (spec->type == ConfigType::kOpenMap) {
      if (!value.empty()) return InvalidArgument("config key '" + key + "' is a map: set its sub-keys (" + key + ".NAME)");
      return Status::Ok();
    }
    SSC_RETURN_IF_ERROR(CheckType(*spec, key, value));
    SSC_RETURN_IF_ERROR(CheckConstraint(*spec, value));
    values_[key] = value;
    return Status::Ok();
  }
  if (registry_->FindOpenMapOwner(key) != nullptr) {
    values_[key] = value;
    return Status::Ok();
  }
  return InvalidArgument("unknown config key '" + key + "'");
}

Result<Config> Config::FromYaml(const std::string& yaml_text, const std::vector<std::string>& overrides) {
  return FromYaml(ConfigRegistry::Global(), yaml_text, overrides);
}

Result<Config> Config::FromYaml(const ConfigRegistry& registry, const std::string& yaml_text,
                                const std::vector<std::string>& overrides) {
  SSC_RETURN_IF_ERROR(registry.status());
  Config cfg(registry);
  std::vector<std::pair<std::string, std::string>> flat;
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (root && !root.IsNull()) SSC_RETURN_IF_ERROR(Flatten(root, "", flat));
  } catch (const YAML::Exception& e) {
    return InvalidArgument(std::string("config is not valid YAML: ") + e.what());
  }
  for (const auto& [k, v] : flat) SSC_RETURN_IF_ERROR(cfg.Set(k, v));
  for (const auto& o : overrides) {
    const auto eq = o.find('=');
    if (eq == std::string::npos || eq == 0) return InvalidArgument("--set expects key=value, got '" + o + "'");
    SSC_RETURN_IF_ERROR(cfg.Set(o.substr(0, eq), o.substr(eq + 1)));
  }
  return cfg;
}

Result<Config> Config::LoadFile(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) return NotFound("cannot read config file '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  auto cfg = FromYaml(ss.str(), overrides);
  if (!cfg.ok()) return cfg.status().WithContext(path);
  return cfg;
}

const std::string& Config::Raw(std::string_view key, ConfigType expected) const {
  const ConfigKey* spec = registry_->Find(key);
  SSC_CHECK_MSG(spec != nullptr, "config key not in schema: " + std::string(key));
  SSC_CHECK_MSG(spec->type == expected, "config key read with the wrong type: " + std::string(key));
  auto it = values_.find(key);
  SSC_CHECK(it != values_.end());
  return it->second;
}

int64_t Config::Int(std::string_view key) const { return *ParseInt(Raw(key, ConfigType::kInt)); }
double Config::Float(std::string_view key) const { return *ParseFloat(Raw(key, ConfigType::kFloat)); }
bool Config::Bool(std::string_view key) const { return *ParseBool(Raw(key, ConfigType::kBool)); }
const std::string& Config::Str(std::string_view key) const { return Raw(key, ConfigType::kString); }

std::vector<int64_t> Config::IntList(std::string_view key) const {
  std::vector<int64_t> out;
  for (auto p : SplitList(Raw(key, ConfigType::kIntList))) out.push_back(*ParseInt(p));
  return out;
}

std::vector<double> Config::FloatList(std::string_view key) const {
  std::vector<double> out;
  for (auto p : SplitList(Raw(key, ConfigType::kFloatList))) out.push_back(*ParseFloat(p));
  return out;
}

std::map<std::string, std::string> Config::Map(std::string_view prefix) const {
  const ConfigKey* spec = registry_->Find(prefix);
  SSC_CHECK_MSG(spec != nullptr && spec->type == ConfigType::kOpenMap, "not an open-map config key: " + std::string(prefix));
  std::map<std::string, std::string> out;
  const std::string p = std::string(prefix) + ".";
  for (auto it = values_.lower_bound(p); it != values_.end() && it->first.compare(0, p.size(), p) == 0; ++it) {
    out.emplace(it->first.substr(p.size()), it->second);
  }
  return out;
}

std::string Config::Dump() const {
  std::string out;
  for (const auto& [k, v] : values_) out += k + ": " + v + "\n";
  return out;
}

std::string Config::DumpWithDocs() const {
  std::string out;
  for (const auto& [k, v] : values_) {
    const ConfigKey* spec = registry_->Find(k);
    if (spec == nullptr) spec = registry_->FindOpenMapOwner(k);
    SSC_CHECK_MSG(spec != nullptr, "a config value without a declared key: " + k);
    out += k + ": " + v + "  # " + spec->doc + "\n";
  }
  return out;
}

}  // namespace ssc
