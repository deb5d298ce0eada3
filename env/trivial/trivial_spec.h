// The spec side of "trivial" (in ssc::env_spec): its parameters and the spec they imply,
// shared by the spec registration and the env (trivial.h, in ssc::env).
#pragma once

#include "env/env_spec.h"

namespace ssc::env {

struct TrivialConfig {
  static constexpr char kName[] = "trivial";

  int size = 0;  // corridor length in cells
  int max_steps = 0;

  // Reads and range-checks the declared params (trivial_spec.cc).
  static Result<TrivialConfig> FromParams(const EnvParams& params);
  EnvSpec Spec() const;
};

}  // namespace ssc::env
