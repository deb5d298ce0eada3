// The spec side of "location2d" (in ssc::env_spec): its parameters and the spec they imply,
// shared by the spec registration and the env (location2d.h, in ssc::env).
#pragma once

#include "env/env_spec.h"

namespace ssc::env {

struct Location2dConfig {
  static constexpr char kName[] = "location2d";

  int size = 0;     // bounding box side in cells
  int room = 0;     // the L's extent in cells
  int cell_px = 0;  // pixels per cell in the observation
  int max_steps = 0;

  // Reads and range-checks the declared params (location2d_spec.cc); room must fit the box.
  static Result<Location2dConfig> FromParams(const EnvParams& params);
  EnvSpec Spec() const;
};

}  // namespace ssc::env
