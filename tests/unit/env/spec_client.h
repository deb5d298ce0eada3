// Stands in for a learner library: a static library that links ssc::env_spec privately and no
// env implementation, so env_spec_test links the spec registrations the way solver_learner
// does (executable -> static library -> ssc::env_spec).
#pragma once

#include <string>
#include <vector>

#include "common/base/status.h"
#include "env/env_spec.h"

namespace ssc::env {

Result<EnvSpec> ClientSpecOf(const std::string& spec_string);
std::vector<std::string> ClientRegisteredEnvSpecs();
// Whether env `name` is registered with a factory / an expert in this program.
bool ClientHasFactory(const std::string& name);
bool ClientHasExpert(const std::string& name);

}  // namespace ssc::env
