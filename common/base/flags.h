// Command-line flags shared by every process: --config FILE, --set key=value (repeatable),
// plus flags a process declares. An unknown flag is an error naming it.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/status.h"

namespace ssc {

class Flags {
 public:
  explicit Flags(std::string program, std::string summary);
  // A flag with a value (--name VALUE or --name=VALUE).
  Flags& Value(const std::string& name, std::string default_value, std::string help);
  // A boolean switch (--name).
  Flags& Switch(const std::string& name, std::string help);
  // Parses argv. Returns Cancelled after printing usage for --help.
  Status Parse(int argc, char** argv);

  const std::string& Get(const std::string& name) const;
  bool Has(const std::string& name) const;  // switch given
  const std::vector<std::string>& positional() const { return positional_; }
  const std::vector<std::string>& overrides() const { return overrides_; }
  std::string Usage() const;

  // --config and --set: loads the experiment config (schema defaults if --config is absent).
  Result<Config> LoadConfig() const;

 private:
  struct Spec { bool is_switch; std::string default_value; std::string help; };
  std::string program_, summary_;
  std::map<std::string, Spec> specs_;
  std::map<std::string, std::string> values_;
  std::vector<std::string> positional_;
  std::vector<std::string> overrides_;
  bool allow_positional_ = false;

 public:
  Flags& AllowPositional() { allow_positional_ = true; return *this; }
};

// main() helper: prints "<program>: error: <message>" and returns the exit code for a status.
int ExitWithError(const std::string& program, const Status& status);

}  // namespace ssc
