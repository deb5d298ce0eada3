#include "common/base/flags.h"

#include <cstdio>

#include <CLI/CLI.hpp>

#include "common/base/check.h"

namespace ssc {
namespace {

// "key: value" lines of Config::Dump() as a map.
std::map<std::string, std::string> DumpLines(const std::string& dump) {
  std::map<std::string, std::string> out;
  size_t start = 0;
  while (start < dump.size()) {
    size_t end = dump.find('\n', start);
    if (end == std::string::npos) end = dump.size();
    const std::string line = dump.substr(start, end - start);
    if (const size_t sep = line.find(": "); sep != std::string::npos) {
      out.emplace(line.substr(0, sep), line.substr(sep + 2));
    }
    start = end + 1;
  }
  return out;
}

}  // namespace

Flags::Flags(std::string program, std::string summary)
    : program_(std::move(program)), app_(std::make_unique<CLI::App>(std::move(summary), program_)) {
  // A value flag given twice keeps the last value; --set and --get collect every occurrence.
  app_->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  // Unknown arguments are collected and reported by Parse() with their name.
  app_->allow_extras(true);
  app_->set_help_flag("--help", "print this help and exit");
  Value("config", "", "experiment config YAML (deploy/experiments/*.yaml)");
  app_->add_option("--set", overrides_, "override a config key: --set key=value (repeatable)")
      ->type_name("KEY=VALUE")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
  app_->add_flag("--print-config", print_config_,
                 "print the effective config (after --config and --set), one 'key: value  # meaning' per line, "
                 "sorted, and exit");
  app_->add_option("--get", get_keys_,
                   "print the effective value of config key KEY and exit (repeatable: one line per key)")
      ->type_name("KEY")
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
}

Flags::~Flags() = default;

Flags& Flags::Value(const std::string& name, std::string default_value, std::string help) {
  SSC_CHECK_MSG(app_->get_option_no_throw("--" + name) == nullptr, "flag declared twice (or reserved): --" + name);
  std::string& slot = values_[name];
  slot = default_value;
  if (!default_value.empty()) help += " (default: " + default_value + ")";
  app_->add_option("--" + name, slot, std::move(help))->type_name("VALUE");
  return *this;
}

Flags& Flags::Switch(const std::string& name, std::string help) {
  SSC_CHECK_MSG(app_->get_option_no_throw("--" + name) == nullptr, "flag declared twice (or reserved): --" + name);
  bool& slot = switches_[name];
  slot = false;
  app_->add_flag("--" + name, slot, std::move(help));
  return *this;
}

Flags& Flags::AllowPositional() {
  if (!allow_positional_) {
    allow_positional_ = true;
    app_->add_option("args", positional_, "arguments")->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  return *this;
}

Status Flags::Parse(int argc, char** argv) {
  try {
    app_->parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::fputs(Usage().c_str(), stdout);
    return Cancelled("help printed");
  } catch (const CLI::ParseError& e) {
    return InvalidArgument(std::string(e.what()) + " (see --help)");
  }
  for (const std::string& extra : app_->remaining()) {
    if (!extra.empty() && extra[0] == '-') {
      return InvalidArgument("unknown flag '" + extra.substr(0, extra.find('=')) + "' (see --help)");
    }
  }
  if (!app_->remaining().empty()) {
    return InvalidArgument("unexpected argument '" + app_->remaining().front() + "' (see --help)");
  }
  if (print_config_ && !get_keys_.empty()) return InvalidArgument("give --print-config or --get, not both");
  if (print_config_ || !get_keys_.empty()) {
    SSC_ASSIGN_OR_RETURN(const std::string text, ConfigQuery());
    std::fputs(text.c_str(), stdout);
    std::fflush(stdout);
    return Cancelled("config printed");
  }
  return Status::Ok();
}

Result<std::string> Flags::ConfigQuery() const {
  SSC_ASSIGN_OR_RETURN(const Config cfg, LoadConfig());
  if (print_config_) return cfg.DumpWithDocs();
  const std::map<std::string, std::string> lines = DumpLines(cfg.Dump());
  std::string out;
  for (const std::string& key : get_keys_) {
    auto it = lines.find(key);
    if (it == lines.end()) return InvalidArgument("--get: '" + key + "' is not a config key (see --print-config)");
    out += it->second + "\n";
  }
  return out;
}

const std::string& Flags::Get(const std::string& name) const {
  auto it = values_.find(name);
  SSC_CHECK_MSG(it != values_.end(), "flag not declared or not a value flag: " + name);
  return it->second;
}

bool Flags::Has(const std::string& name) const {
  auto it = switches_.find(name);
  SSC_CHECK_MSG(it != switches_.end(), "flag not declared or not a switch: " + name);
  return it->second;
}

std::string Flags::Usage() const { return app_->help(); }

Result<Config> Flags::LoadConfig() const {
  const std::string& path = Get("config");
  if (path.empty()) return Config::FromYaml("", overrides_);
  return Config::LoadFile(path, overrides_);
}

int ExitWithError(const std::string& program, const Status& status) {
  if (status.ok()) return 0;
  if (status.code() == StatusCode::kCancelled) return 0;
  std::fprintf(stderr, "%s: error: %s\n", program.c_str(), status.message().c_str());
  return 2;
}

}  // namespace ssc
