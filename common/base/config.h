// One YAML experiment config drives every process. Nested YAML maps flatten to dotted keys
// ("learner.batch_size"); `--set key=value` overrides come after the file. Every key is declared
// once, by the component that reads it, in a table beside the options struct it fills
// (config_table.h); the tables register themselves into one ConfigRegistry at static
// initialisation, and every executable links every table (ssc::config_tables), so each process
// knows the keys of all. An unknown key is an error that names it, a value of the wrong type is
// an error that names key, value and type, a value outside the key's range or choices is an
// error that names the key and the range.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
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

// Allowed string values computed when a value is checked (e.g. the names in a registry that is
// filled at static initialisation, after the table was declared).
using ConfigChoicesFn = std::function<std::vector<std::string>()>;

// One declared key. `constraint` (checked once, when a value is set, with the key named in the
// error):
//   ""             anything of the type;
//   "[lo,hi]"      a number range; '(' / ')' exclude the bound, "inf" / "-inf" leave it open
//                  (for lists: every element);
//   "a|b|c"        a string that is one of the listed values.
// `choices`, when set, lists the allowed string values instead of `constraint`.
struct ConfigKey {
  std::string key;
  ConfigType type;
  std::string default_value;
  std::string doc;
  std::string constraint = {};
  ConfigChoicesFn choices = {};
  std::string owner = {};  // who declared it (a table's name), for duplicate-key errors
};

// Checks `value` (already of the key's type) against spec's constraint or choices; the error
// names the key and what is allowed.
Status CheckConstraint(const ConfigKey& spec, std::string_view value);

// The union of every registered table. Registration happens at static initialisation
// (ConfigRegistrar); lookups after main() starts. A key declared twice is recorded and reported
// by status(), naming both owners.
class ConfigRegistry {
 public:
  ConfigRegistry() = default;
  // The index points into keys_: not copied or moved.
  ConfigRegistry(const ConfigRegistry&) = delete;
  ConfigRegistry& operator=(const ConfigRegistry&) = delete;

  // The registry every process uses (function-local static: safe from any static initialiser).
  static ConfigRegistry& Global();

  // Adds `keys` under `owner` (each key's owner is set to it).
  void Add(std::string_view owner, const std::vector<ConfigKey>& keys);
  // Ok, or the first key declared by two owners (both named).
  Status status() const;

  const ConfigKey* Find(std::string_view key) const;
  // The open-map key that `key` is a sub-key of ("env.params" for "env.params.size").
  const ConfigKey* FindOpenMapOwner(std::string_view key) const;
  // In registration order; references stay valid while keys are added.
  const std::deque<ConfigKey>& keys() const { return keys_; }

 private:
  std::deque<ConfigKey> keys_;
  std::map<std::string, const ConfigKey*, std::less<>> index_;
  std::vector<std::string> conflicts_;
};

// Every key any process understands: ConfigRegistry::Global().keys().
const std::deque<ConfigKey>& ConfigSchema();

class Config {
 public:
  // Defaults of every key of `registry`. A registry with a duplicate key is a programmer error
  // (aborts naming both owners); FromYaml / LoadFile return it as a Status instead.
  Config();
  explicit Config(const ConfigRegistry& registry);  // `registry` outlives the Config
  static Result<Config> LoadFile(const std::string& path, const std::vector<std::string>& overrides = {});
  static Result<Config> FromYaml(const std::string& yaml_text, const std::vector<std::string>& overrides = {});
  static Result<Config> FromYaml(const ConfigRegistry& registry, const std::string& yaml_text,
                                 const std::vector<std::string>& overrides = {});

  // Sets one value ("key=value" overrides go through here): validates key, type and range.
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
  // The same lines, each followed by its key's doc: "key: value  # doc" (--print-config); an
  // open map's sub-keys carry the map's doc.
  std::string DumpWithDocs() const;

 private:
  const std::string& Raw(std::string_view key, ConfigType expected) const;

  const ConfigRegistry* registry_;
  std::map<std::string, std::string, std::less<>> values_;
};

// Parsing helpers shared with the env registry (strict: the whole string must parse).
Result<int64_t> ParseInt(std::string_view s);
Result<double> ParseFloat(std::string_view s);
Result<bool> ParseBool(std::string_view s);

}  // namespace ssc
