// One YAML experiment config drives every process. Nested YAML maps flatten to dotted keys
// ("learner.batch_size"); `--set key=value` overrides come after the file. Every key must be
// declared in the schema (config_schema.cc): an unknown key is an error that names it, a
// value of the wrong type is an error that names key, value and type.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"

namespace ssc {

enum class ConfigType {
  kInt,
  kFloat,
  kBool,
  kString,
  kIntList,    // "16,32,32" or a YAML sequence
  kFloatList,
  kOpenMap,    // any sub-key accepted ("env.params.size"); its owner validates them
};

// `constraint` (checked once, when a value is set, with the key named in the error):
//   ""             anything of the type;
//   "[lo,hi]"      a number range; '(' / ')' exclude the bound, "inf" / "-inf" leave it open
//                  (for lists: every element);
//   "a|b|c"        a string that is one of the listed values.
struct ConfigKey {
  std::string_view key;
  ConfigType type;
  std::string_view default_value;
  std::string_view doc;
  std::string_view constraint = {};
};

// Checks `value` (already of the key's type) against spec.constraint; the error names the key.
Status CheckConstraint(const ConfigKey& spec, std::string_view value);

// Every key any process understands (defined in config_schema.cc).
std::span<const ConfigKey> ConfigSchema();

class Config {
 public:
  // Schema defaults only.
  Config();
  static Result<Config> LoadFile(const std::string& path, const std::vector<std::string>& overrides = {});
  static Result<Config> FromYaml(const std::string& yaml_text, const std::vector<std::string>& overrides = {});

  // Sets one value ("key=value" overrides go through here): validates key and type.
  Status Set(const std::string& key, const std::string& value);

  // Typed getters. Asking for a key not in the schema is a programmer error (aborts);
  // the values were type-checked when set.
  int64_t Int(std::string_view key) const;
  double Float(std::string_view key) const;
  bool Bool(std::string_view key) const;
  const std::string& Str(std::string_view key) const;
  std::vector<int64_t> IntList(std::string_view key) const;
  std::vector<double> FloatList(std::string_view key) const;
  // Sub-keys of an open map: Map("env.params") -> {"size": "16", ...}.
  std::map<std::string, std::string> Map(std::string_view prefix) const;

  // Effective config, one "key: value" per line, sorted; written into the run directory.
  std::string Dump() const;

 private:
  static const ConfigKey* Find(std::string_view key);
  static const ConfigKey* FindOpenMapOwner(std::string_view key);
  const std::string& Raw(std::string_view key, ConfigType expected) const;

  std::map<std::string, std::string, std::less<>> values_;
};

// Parsing helpers shared with the env registry (strict: the whole string must parse).
Result<int64_t> ParseInt(std::string_view s);
Result<double> ParseFloat(std::string_view s);
Result<bool> ParseBool(std::string_view s);

}  // namespace ssc
