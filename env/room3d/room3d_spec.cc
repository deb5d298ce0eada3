#include "env/room3d/room3d_spec.h"

#include <string>
#include <utility>
#include <vector>

namespace ssc::env {
namespace {

const std::vector<std::pair<std::string, Room3dConfig::Task>>& TaskNames() {
  static const std::vector<std::pair<std::string, Room3dConfig::Task>> names = {
      {"colour", Room3dConfig::Task::kColour},
      {"colour_pair", Room3dConfig::Task::kColourPair},
      {"recoloured", Room3dConfig::Task::kRecoloured},
      {"recoloured_pair", Room3dConfig::Task::kRecolouredPair},
      {"location", Room3dConfig::Task::kLocation}};
  return names;
}

}  // namespace

Result<Room3dConfig> Room3dConfig::FromParams(const EnvParams& p) {
  Room3dConfig c;
  SSC_ASSIGN_OR_RETURN(std::string task, p.Str("task"));
  bool known = false;
  std::string choices;
  for (const auto& [name, value] : TaskNames()) {
    choices += (choices.empty() ? "" : ", ") + name;
    if (name == task) c.task = value, known = true;
  }
  if (!known) {
    return InvalidArgument("env 'room3d' param 'task': '" + task + "' is not one of " + choices);
  }
  // The renderer's limit is 4096 a side; a bigger observation would not fit a trajectory anyway.
  SSC_ASSIGN_OR_RETURN(int64_t height, p.Int("height", 1, 1024));
  SSC_ASSIGN_OR_RETURN(int64_t width, p.Int("width", 1, 1024));
  SSC_ASSIGN_OR_RETURN(int64_t pillows, p.Int("pillows", 1, 16));
  SSC_ASSIGN_OR_RETURN(int64_t shelves, p.Int("shelves", 0, 6));
  SSC_ASSIGN_OR_RETURN(int64_t max_steps, p.Int("max_steps", 1, 1000000));
  SSC_ASSIGN_OR_RETURN(double epsilon, p.Float("epsilon", 1e-3, 1.0));
  SSC_ASSIGN_OR_RETURN(double radius, p.Float("location_radius", 0.05, 3.0));
  SSC_ASSIGN_OR_RETURN(double oracle_views, p.Float("oracle_views", 0.0, 1.0));
  c.height = static_cast<int>(height);
  c.width = static_cast<int>(width);
  c.pillows = static_cast<int>(pillows);
  c.shelves = static_cast<int>(shelves);
  c.max_steps = static_cast<int>(max_steps);
  c.epsilon = static_cast<float>(epsilon);
  c.location_radius = static_cast<float>(radius);
  c.oracle_views = static_cast<float>(oracle_views);
  return c;
}

EnvSpec Room3dConfig::Spec() const {
  GoalSpace goal;
  goal.dim = goal_dim();
  goal.low.assign(goal.dim, 0.0f);
  goal.high.assign(goal.dim, location() ? kRoomSize : 1.0f);
  return EnvSpec{/*name=*/kName, /*height=*/height, /*width=*/width, /*channels=*/3,
                 /*num_actions=*/kNumActions, /*goal=*/goal, /*max_steps=*/max_steps};
}

// Defined in room3d.cc (library ssc_env_room3d, which links Bullet and OSMesa); weak, so null in
// a program that reads specs only (env/env.h, "One registration per env").
[[gnu::weak]] Result<std::unique_ptr<Env>> MakeRoom3dEnv(const EnvParams& params);
[[gnu::weak]] Result<int> Room3dExpert(const Env& env);

namespace {

const EnvRegistrar kRoom3d({
    /*name=*/Room3dConfig::kName,
    /*doc=*/"3D room (paper B.3): make a colour (pair) appear at the centre of view, or reach (x, y); Bullet + OSMesa",
    /*params=*/{{"task", "colour", "colour | colour_pair | recoloured | recoloured_pair | location"},
                {"height", "72", "observation height in pixels (1..1024)"},
                {"width", "96", "observation width in pixels (1..1024)"},
                {"pillows", "6", "pillow-like objects (1..16), on the floor and on shelves"},
                {"shelves", "3", "wall-mounted shelves (0..6)"},
                {"max_steps", "500", "step limit"},
                {"epsilon", "0.1", "colour tasks: L2 tolerance of each patch's mean colour"},
                {"location_radius", "0.4", "location task: success radius in metres"},
                {"oracle_views", "0",
                 "colour tasks: share (0..1) of oracle goals that are whole faces in view from the agent's place "
                 "(walls, floor, furniture, pillows); the rest are tops of pillows the expert can fetch"}},
    /*spec=*/[](const EnvParams& p) -> Result<EnvSpec> {
      SSC_ASSIGN_OR_RETURN(Room3dConfig config, Room3dConfig::FromParams(p));
      return config.Spec();
    },
    /*factory=*/&MakeRoom3dEnv, /*expert=*/&Room3dExpert});

}  // namespace
}  // namespace ssc::env
