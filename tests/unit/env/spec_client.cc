#include "tests/unit/env/spec_client.h"

namespace ssc::env {

Result<EnvSpec> ClientSpecOf(const std::string& spec_string) { return SpecOf(std::string_view(spec_string)); }

std::vector<std::string> ClientRegisteredEnvSpecs() { return RegisteredEnvSpecs(); }

bool ClientHasFactory(const std::string& name) {
  const EnvRegistration* reg = FindEnv(name);
  return reg != nullptr && reg->factory != nullptr;
}

bool ClientHasExpert(const std::string& name) {
  const EnvRegistration* reg = FindEnv(name);
  return reg != nullptr && reg->expert != nullptr;
}

}  // namespace ssc::env
