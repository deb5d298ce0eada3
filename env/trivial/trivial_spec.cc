#include "env/trivial/trivial_spec.h"

namespace ssc::env {

Result<TrivialConfig> TrivialConfig::FromParams(const EnvParams& p) {
  SSC_ASSIGN_OR_RETURN(int64_t size, p.Int("size", 2, 64));
  SSC_ASSIGN_OR_RETURN(int64_t max_steps, p.Int("max_steps", 1, 1000000));
  return TrivialConfig{static_cast<int>(size), static_cast<int>(max_steps)};
}

EnvSpec TrivialConfig::Spec() const {
  return EnvSpec{/*name=*/kName, /*height=*/1, /*width=*/size, /*channels=*/3, /*num_actions=*/2,
                 /*goal=*/GoalSpace{1, {0.0f}, {static_cast<float>(size - 1)}}, /*max_steps=*/max_steps};
}

// Defined in trivial.cc (library ssc_env_trivial); weak, so null in a program that reads specs
// only (env/env.h, "One registration per env").
[[gnu::weak]] Result<std::unique_ptr<Env>> MakeTrivialEnv(const EnvParams& params);
[[gnu::weak]] Result<int> TrivialExpert(const Env& env);

namespace {

const EnvRegistrar kTrivial({
    /*name=*/TrivialConfig::kName,
    /*doc=*/"smoke test: 1D corridor, goal = a cell index, 2 actions",
    /*params=*/{{"size", "5", "corridor length in cells (2..64)"}, {"max_steps", "10", "step limit"}},
    /*spec=*/[](const EnvParams& p) -> Result<EnvSpec> {
      SSC_ASSIGN_OR_RETURN(TrivialConfig config, TrivialConfig::FromParams(p));
      return config.Spec();
    },
    /*factory=*/&MakeTrivialEnv, /*expert=*/&TrivialExpert});

}  // namespace
}  // namespace ssc::env
