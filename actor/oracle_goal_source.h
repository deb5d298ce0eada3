// The "oracle" goal source's options (oracle_goal_source.cc): for ablations of what a setter's
// unreachable goals cost the solver, a share of the oracle's goals replaced by goals no expert
// reaches; and a share replaced by uniform goals (the random-goals baseline mixed in: where the
// eval distribution is uniform, its reachable part is then trained on). The actor.oracle_* keys
// fill it (actor_keys.cc); the member initializers are the defaults (the oracle as it is).
#pragma once

#include "common/base/config_table.h"

namespace ssc::actor {

struct OracleInvalidMix {
  double share = 0.0;  // probability that an episode's goal is an invalid one
  double near = 0.0;   // > 0: within this distance (goal units) of a valid goal; 0: anywhere
  double uniform_share = 0.0;  // probability that an episode's goal is uniform over the goal box
};

// The actor.oracle_* keys (actor_keys.cc).
const ConfigTable<OracleInvalidMix>& OracleInvalidMixKeys();

}  // namespace ssc::actor
