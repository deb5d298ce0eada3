#include "env/alchemy/alchemy_spec.h"

namespace ssc::env {

Result<AlchemyConfig> AlchemyConfig::FromParams(const EnvParams& p) {
  SSC_ASSIGN_OR_RETURN(int64_t objects, p.Int("objects", 1, kMaxObjects));
  SSC_ASSIGN_OR_RETURN(double epsilon, p.Float("epsilon", 1e-6, 1.0));
  SSC_ASSIGN_OR_RETURN(int64_t max_steps, p.Int("max_steps", 1, 1000000));
  return AlchemyConfig{static_cast<int>(objects), static_cast<float>(epsilon), static_cast<int>(max_steps)};
}

EnvSpec AlchemyConfig::Spec() const {
  constexpr int kPx = kGrid * kCellPx;  // 22
  return EnvSpec{/*name=*/kName, /*height=*/kPx, /*width=*/kPx, /*channels=*/3, /*num_actions=*/4,
                 /*goal=*/GoalSpace{4, {0, 0, 0, 0}, {1, 1, 1, 1}}, /*max_steps=*/max_steps};
}

// Defined in alchemy.cc (library ssc_env_alchemy); weak, so null in a program that reads specs
// only (env/env.h, "One registration per env").
[[gnu::weak]] Result<std::unique_ptr<Env>> MakeAlchemyEnv(const EnvParams& params);
[[gnu::weak]] Result<int> AlchemyExpert(const Env& env);

namespace {

const EnvRegistrar kAlchemy({
    /*name=*/AlchemyConfig::kName,
    /*doc=*/"grid-world alchemy (paper B.2): combine two-coloured objects by component-wise max",
    /*params=*/{{"objects", "4", "objects in the room (1..8)"},
                {"epsilon", "0.05", "success tolerance, max-abs over the 4 goal numbers"},
                {"max_steps", "100", "step limit"}},
    /*spec=*/[](const EnvParams& p) -> Result<EnvSpec> {
      SSC_ASSIGN_OR_RETURN(AlchemyConfig config, AlchemyConfig::FromParams(p));
      return config.Spec();
    },
    /*factory=*/&MakeAlchemyEnv, /*expert=*/&AlchemyExpert});

}  // namespace
}  // namespace ssc::env
