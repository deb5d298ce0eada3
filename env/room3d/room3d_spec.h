// The spec side of "room3d" (in ssc::env_spec): its parameters and the spec they imply, shared by
// the spec registration and the env (room3d.h, in ssc::env, which links Bullet and OSMesa).
#pragma once

#include <string>

#include "env/env_spec.h"

namespace ssc::env {

struct Room3dConfig {
  static constexpr char kName[] = "room3d";

  // The paper's tasks (section 4, appendix B.3); the recoloured ones are the conditioning
  // experiment's room (every surface in one of two colours per episode).
  enum class Task { kColour, kColourPair, kRecoloured, kRecolouredPair, kLocation };

  // The room's bounding box is [0, kRoomSize]^2 metres; the L is that square minus its
  // upper-right quadrant (x >= kRoomSize/2 and y >= kRoomSize/2), as location2d's L.
  static constexpr float kRoomSize = 6.0f;
  static constexpr int kNumActions = 45;  // the table in env/README.md, room3d section

  Task task = Task::kColour;
  int height = 72, width = 96;  // observation (the paper's 72x96)
  int pillows = 6;              // pillow-like objects, some on the floor, some on shelves
  int shelves = 3;              // wall-mounted shelves
  int max_steps = 500;
  float epsilon = 0.1f;         // colour tasks: L2 tolerance per patch
  float location_radius = 0.4f; // location task: success radius in metres
  // Colour tasks' oracle (SampleValidGoal): with probability oracle_views the colour of a whole
  // face in view from where the agent stands (walls, floor, ceiling, furniture, pillows: found
  // by turning and looking), else the top of a pillow the expert can fetch (the paper's object
  // colours, found by walking up to it).
  float oracle_views = 0.0f;

  bool pair() const { return task == Task::kColourPair || task == Task::kRecolouredPair; }
  bool recoloured() const { return task == Task::kRecoloured || task == Task::kRecolouredPair; }
  bool location() const { return task == Task::kLocation; }
  int goal_dim() const { return location() ? 2 : pair() ? 6 : 3; }

  // Reads and checks the declared params (room3d_spec.cc); errors name the param.
  static Result<Room3dConfig> FromParams(const EnvParams& params);
  EnvSpec Spec() const;
};

}  // namespace ssc::env
