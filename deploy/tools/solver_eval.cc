// solver_eval: success rate of solver checkpoints on the env's fixed eval goal distribution
// (--goals desired / valid: on its desired distribution or its oracle's goals instead, from the
// same episode seeds). --policy random evaluates the uniform random policy on the same episodes
// instead (no checkpoint: one line, "checkpoint": "random").
// Prints one JSON line per checkpoint: {"checkpoint":..,"updates":..,"frames":..,"episodes":..,"success":..};
// with --per-episode also "goal_dim", "goals" and "starts" (flat, goal_dim floats per episode;
// starts only where the env reports a start) and "succeeded" (0/1), for maps of where it fails.
// --temperature T samples the checkpoints' actions from softmax(logits / T) (0: the most likely).
//   solver_eval --config CFG [--episodes 500] [--seed 7] [--goals eval|desired|valid] [--per-episode]
//       [--temperature 1] (CKPT... | --policy random)
#include <cstdio>

#include "actor/actor.h"
#include "actor/evaluate.h"
#include "actor/policy.h"
#include "common/base/flags.h"
#include "common/base/json.h"
#include "common/nn/checkpoint.h"
#include "env/env.h"

namespace {

ssc::Status Run(int argc, char** argv) {
  ssc::Flags flags("solver_eval", "eval success of solver checkpoints (no DDS)");
  flags.Value("episodes", "500", "eval episodes per checkpoint").Value("seed", "7", "eval seed")
      .Value("goals", "eval", "goal distribution of the episodes: eval (the env's fixed one), desired or valid (the oracle's)")
      .Value("policy", "checkpoints", "checkpoints (the positional CKPT files) or random (the uniform policy, no CKPT)")
      .Value("temperature", "1", "checkpoints: actions from softmax(logits / T); 1 the policy as trained, 0 its most "
             "likely action")
      .Switch("per-episode", "add each episode's goal, start and success to the JSON line")
      .AllowPositional();
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  SSC_ASSIGN_OR_RETURN(ssc::Config cfg, flags.LoadConfig());
  SSC_ASSIGN_OR_RETURN(int64_t episodes, ssc::ParseInt(flags.Get("episodes")));
  SSC_ASSIGN_OR_RETURN(int64_t seed, ssc::ParseInt(flags.Get("seed")));
  const std::string& policy_kind = flags.Get("policy");
  if (policy_kind != "checkpoints" && policy_kind != "random") {
    return ssc::InvalidArgument("--policy must be checkpoints or random, got '" + policy_kind + "'");
  }
  const bool random = policy_kind == "random";
  SSC_ASSIGN_OR_RETURN(double temperature, ssc::ParseFloat(flags.Get("temperature")));
  if (random && temperature != 1.0) return ssc::InvalidArgument("--policy random takes no --temperature");
  if (!random && flags.positional().empty()) return ssc::InvalidArgument("no checkpoint given");
  if (random && !flags.positional().empty()) return ssc::InvalidArgument("--policy random takes no checkpoint");
  const std::string& goals = flags.Get("goals");
  if (goals != "eval" && goals != "desired" && goals != "valid") {
    return ssc::InvalidArgument("--goals must be eval, desired or valid, got '" + goals + "'");
  }
  const auto which = goals == "desired" ? ssc::actor::EvalGoals::kDesired
                     : goals == "valid" ? ssc::actor::EvalGoals::kValid
                                        : ssc::actor::EvalGoals::kEval;
  SSC_ASSIGN_OR_RETURN(auto probe, ssc::env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(const ssc::actor::ActorOptions options, ssc::actor::ActorKeys().Read(cfg));
  const int K = static_cast<int>(std::min<int64_t>(options.num_envs, episodes));
  auto print = [&](const ssc::actor::EvalResult& r, ssc::JsonObject& o) {
    o.Add("episodes", r.episodes).Add("success", r.success_rate());
    if (flags.Has("per-episode")) {
      auto doubles = [](const auto& v) { return std::vector<double>(v.begin(), v.end()); };
      o.Add("goal_dim", r.goal_dim).Add("goals", doubles(r.goals)).Add("succeeded", doubles(r.succeeded));
      if (!r.starts.empty()) o.Add("starts", doubles(r.starts));
    }
    std::printf("%s\n", o.Str().c_str());
    std::fflush(stdout);
  };
  if (random) {
    auto policy = ssc::actor::UniformPolicy(probe->spec().num_actions);
    SSC_ASSIGN_OR_RETURN(ssc::actor::EvalResult r,
                         ssc::actor::EvaluateSolver(cfg, *policy, episodes, static_cast<uint64_t>(seed), which));
    ssc::JsonObject o;
    o.Add("checkpoint", "random");
    print(r, o);
    return ssc::Status::Ok();
  }
  SSC_ASSIGN_OR_RETURN(auto policy, ssc::actor::SolverPolicy::Create(cfg, probe->spec(), K, 0));
  for (const std::string& path : flags.positional()) {
    SSC_ASSIGN_OR_RETURN(ssc::nn::Checkpoint ckpt, ssc::nn::ReadCheckpoint(path));
    SSC_RETURN_IF_ERROR(policy->Load(ckpt.params, ckpt.layout_hash).WithContext(path));
    SSC_ASSIGN_OR_RETURN(ssc::actor::EvalResult r,
                         ssc::actor::EvaluateSolver(cfg, *policy, episodes, static_cast<uint64_t>(seed), which,
                                                    temperature));
    ssc::JsonObject o;
    o.Add("checkpoint", path)
        .Add("updates", ckpt.counters.count("updates") ? ckpt.counters.at("updates") : int64_t{-1})
        .Add("frames", ckpt.counters.count("frames") ? ckpt.counters.at("frames") : int64_t{-1});
    print(r, o);
  }
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) { return ssc::ExitWithError("solver_eval", Run(argc, argv)); }
