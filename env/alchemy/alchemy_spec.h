// The spec side of "alchemy" (in ssc::env_spec): its parameters and the spec they imply,
// shared by the spec registration and the env (alchemy.h, in ssc::env).
#pragma once

#include "env/env_spec.h"

namespace ssc::env {

struct AlchemyConfig {
  static constexpr char kName[] = "alchemy";
  static constexpr int kGrid = 11;  // 9x9 room + wall
  static constexpr int kCellPx = 2;
  static constexpr int kMaxObjects = 8;

  int num_objects = 0;
  float epsilon = 0.0f;
  int max_steps = 0;

  // Reads and range-checks the declared params (alchemy_spec.cc).
  static Result<AlchemyConfig> FromParams(const EnvParams& params);
  EnvSpec Spec() const;
};

}  // namespace ssc::env
