// Command-line flags shared by every process, over CLI11: --config FILE, --set key=value
// (repeatable), --help, --print-config and --get KEY (print the effective config, or one value
// of it, and exit 0: scripts ask a process instead of parsing YAML), plus flags a process
// declares. An unknown flag is an error naming it.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/status.h"

namespace CLI {
class App;
}  // namespace CLI

namespace ssc {

class Flags {
 public:
  explicit Flags(std::string program, std::string summary);
  ~Flags();
  Flags(const Flags&) = delete;
  Flags& operator=(const Flags&) = delete;

  // A flag with a value (--name VALUE or --name=VALUE); given twice, the last one wins.
  Flags& Value(const std::string& name, std::string default_value, std::string help);
  // A boolean switch (--name).
  Flags& Switch(const std::string& name, std::string help);
  // Arguments that are not flags are collected in positional() instead of being an error.
  Flags& AllowPositional();
  // Parses argv. Returns Cancelled after printing to stdout for --help (the usage),
  // --print-config (Config::DumpWithDocs() of the effective config: each key's value and
  // meaning) and --get KEY (just that key's value, one line per --get); a config that fails to
  // load is returned as its error.
  Status Parse(int argc, char** argv);

  const std::string& Get(const std::string& name) const;
  bool Has(const std::string& name) const;  // switch given
  const std::vector<std::string>& positional() const { return positional_; }
  const std::vector<std::string>& overrides() const { return overrides_; }
  std::string Usage() const;

  // --config and --set: loads the experiment config (schema defaults if --config is absent).
  Result<Config> LoadConfig() const;

 private:
  // --print-config / --get: the text to print, or the config's error.
  Result<std::string> ConfigQuery() const;

  std::string program_;
  std::unique_ptr<CLI::App> app_;
  // CLI11 writes parsed values through references into these (std::map nodes do not move).
  std::map<std::string, std::string> values_;
  std::map<std::string, bool> switches_;
  std::vector<std::string> positional_;
  std::vector<std::string> overrides_;
  std::vector<std::string> get_keys_;
  bool print_config_ = false;
  bool allow_positional_ = false;
};

// main() helper: prints "<program>: error: <message>" and returns the exit code for a status
// (0 for ok and Cancelled, 2 otherwise).
int ExitWithError(const std::string& program, const Status& status);

}  // namespace ssc
