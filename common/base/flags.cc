#include "common/base/flags.h"

#include <cstdio>

#include "common/base/check.h"

namespace ssc {

Flags::Flags(std::string program, std::string summary) : program_(std::move(program)), summary_(std::move(summary)) {
  Value("config", "", "experiment config YAML (deploy/experiments/*.yaml)");
  specs_["set"] = {false, "", "override a config key: --set key=value (repeatable)"};
  Switch("help", "print this help");
}

Flags& Flags::Value(const std::string& name, std::string default_value, std::string help) {
  specs_[name] = {false, default_value, std::move(help)};
  values_[name] = std::move(default_value);
  return *this;
}

Flags& Flags::Switch(const std::string& name, std::string help) {
  specs_[name] = {true, "", std::move(help)};
  return *this;
}

Status Flags::Parse(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0) {
      if (!allow_positional_) return InvalidArgument("unexpected argument '" + arg + "' (see --help)");
      positional_.push_back(arg);
      continue;
    }
    std::string name = arg.substr(2);
    std::string value;
    bool has_value = false;
    if (auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto it = specs_.find(name);
    if (it == specs_.end()) return InvalidArgument("unknown flag '--" + name + "' (see --help)");
    if (it->second.is_switch) {
      if (has_value) return InvalidArgument("flag '--" + name + "' takes no value");
      values_[name] = "1";
      continue;
    }
    if (!has_value) {
      if (i + 1 >= argc) return InvalidArgument("flag '--" + name + "' needs a value");
      value = argv[++i];
    }
    if (name == "set") {
      overrides_.push_back(value);
    } else {
      values_[name] = value;
    }
  }
  if (Has("help")) {
    std::fputs(Usage().c_str(), stdout);
    return Cancelled("help printed");
  }
  return Status::Ok();
}

const std::string& Flags::Get(const std::string& name) const {
  auto it = values_.find(name);
  SSC_CHECK_MSG(it != values_.end(), "flag not declared or not a value flag: " + name);
  return it->second;
}

bool Flags::Has(const std::string& name) const { return values_.count(name) && specs_.at(name).is_switch; }

std::string Flags::Usage() const {
  std::string out = "usage: " + program_ + " [flags]\n" + summary_ + "\n\nflags:\n";
  for (const auto& [name, spec] : specs_) {
    out += "  --" + name + (spec.is_switch ? "" : " VALUE");
    out += "\n      " + spec.help;
    if (!spec.default_value.empty()) out += " (default: " + spec.default_value + ")";
    out += "\n";
  }
  return out;
}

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
