#include "env/location2d/location2d_spec.h"

namespace ssc::env {

Result<Location2dConfig> Location2dConfig::FromParams(const EnvParams& p) {
  SSC_ASSIGN_OR_RETURN(int64_t size, p.Int("size", 2, 256));
  SSC_ASSIGN_OR_RETURN(int64_t room, p.Int("room", 2, size));
  SSC_ASSIGN_OR_RETURN(int64_t cell_px, p.Int("cell_px", 1, 8));
  SSC_ASSIGN_OR_RETURN(int64_t max_steps, p.Int("max_steps", 1, 1000000));
  return Location2dConfig{static_cast<int>(size), static_cast<int>(room), static_cast<int>(cell_px),
                          static_cast<int>(max_steps)};
}

EnvSpec Location2dConfig::Spec() const {
  return EnvSpec{/*name=*/kName, /*height=*/size * cell_px, /*width=*/size * cell_px, /*channels=*/3,
                 /*num_actions=*/4,
                 /*goal=*/GoalSpace{2, {0, 0}, {static_cast<float>(size), static_cast<float>(size)}},
                 /*max_steps=*/max_steps};
}

// Defined in location2d.cc (library ssc_env_location2d); weak, so null in a program that reads specs
// only (env/env.h, "One registration per env").
[[gnu::weak]] Result<std::unique_ptr<Env>> MakeLocation2dEnv(const EnvParams& params);
[[gnu::weak]] Result<int> Location2dExpert(const Env& env);

namespace {

const EnvRegistrar kLocation2d({
    /*name=*/Location2dConfig::kName,
    /*doc=*/"2D location finding: reach the cell holding goal (x, y) in an L-shaped room",
    /*params=*/{{"size", "16", "bounding box side in cells; goals live in [0, size]^2"},
                {"room", "10", "the L's extent in cells (2..size); its upper-right quadrant is cut"},
                {"cell_px", "2", "pixels per cell in the observation (1..8)"},
                {"max_steps", "50", "step limit"}},
    /*spec=*/[](const EnvParams& p) -> Result<EnvSpec> {
      SSC_ASSIGN_OR_RETURN(Location2dConfig config, Location2dConfig::FromParams(p));
      return config.Spec();
    },
    /*factory=*/&MakeLocation2dEnv, /*expert=*/&Location2dExpert});

}  // namespace
}  // namespace ssc::env
