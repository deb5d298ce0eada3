// Can the setter of an experiment config learn to propose goals that are valid in their own
// episode, without a solver? On an env whose episodes differ in which goals they allow (alchemy:
// each episode draws its objects' colours anew), a setter must read them off the first
// observation (paper section 3.2, "conditioning"). Here the config's setter (its conditioning,
// flow, Adam) is trained by the validity loss alone (feasibility, coverage and desirability
// off: there is no solver) on the achieved goals of episodes played by a uniform random policy,
// which is what the setter learner receives before the solver learns; --policy expert plays the
// env's expert toward an oracle goal instead (what a solver that succeeds on its goals
// achieves). One thread, no DDS.
//
// Every --report_every steps, on --heldout episodes never trained on, it reports the share of
// the setter's goals (f ~ U(0,1), --samples per episode) that the env calls valid in that
// episode, the same share when each episode is given goals conditioned on another held-out
// episode (the control: equal shares mean the setter does not read its observation) and the mean
// absolute difference between those two goals per coordinate, the share
// of uniform goals, and the mean log-density of the held-out episodes' achieved goals. One JSON
// line at the end; progress on stderr.
//   bench_setter_validity --config runs/study-stability/configs/alchemy-paper.yaml
//       [--steps 3000] [--episodes 20000] [--heldout 300] [--samples 4] [--policy random|expert]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/nn/nn.h"
#include "common/process/process.h"
#include "env/env.h"
#include "env/experts.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_trainer.h"

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// One episode from its first state to its end under `policy`; the example carries the first
// observation, its conditioning and the achieved goal (if any).
ssc::Result<ssc::setter::SetterExample> Play(ssc::env::Env& env, uint64_t seed, bool expert, ssc::Rng& rng) {
  const ssc::env::EnvSpec& spec = env.spec();
  env.Reset(seed);
  ssc::setter::SetterExample x;
  x.first_observation.resize(static_cast<size_t>(spec.obs_size()));
  env.FirstObservation(x.first_observation);
  x.conditioning.resize(ssc::env::kConditioningSize);
  env.ConditioningObservation(x.conditioning);
  x.goal.resize(static_cast<size_t>(spec.goal.dim));
  if (expert) {
    if (!env.SampleValidGoal(rng, x.goal)) return ssc::FailedPrecondition("env '" + spec.name + "' gave no oracle goal");
  } else {
    env.SampleEvalGoal(rng, x.goal);
  }
  env.SetGoal(x.goal);
  while (!env.episode_done()) {
    int action = static_cast<int>(rng.UniformInt(spec.num_actions));
    if (expert) {
      SSC_ASSIGN_OR_RETURN(action, ssc::env::ExpertAction(env));
    }
    env.Step(action);
  }
  x.success = env.success();
  x.achieved_goal.resize(x.goal.size());
  x.has_achieved_goal = env.AchievedGoal(x.achieved_goal);
  x.feasibility = static_cast<float>(rng.Uniform());
  return x;
}

ssc::Status Run(const ssc::Config& cfg, const ssc::Flags& flags) {
  SSC_ASSIGN_OR_RETURN(const int64_t steps, ssc::ParseInt(flags.Get("steps")));
  SSC_ASSIGN_OR_RETURN(const int64_t report_every, ssc::ParseInt(flags.Get("report_every")));
  SSC_ASSIGN_OR_RETURN(const int64_t episodes, ssc::ParseInt(flags.Get("episodes")));
  SSC_ASSIGN_OR_RETURN(const int64_t heldout, ssc::ParseInt(flags.Get("heldout")));
  SSC_ASSIGN_OR_RETURN(const int64_t samples, ssc::ParseInt(flags.Get("samples")));
  const std::string policy = flags.Get("policy");
  if (steps < 1 || report_every < 1 || episodes < 1 || heldout < 2 || samples < 1) {
    return ssc::InvalidArgument("--steps, --report_every, --episodes, --samples must be >= 1 and --heldout >= 2");
  }
  if (policy != "random" && policy != "expert") {
    return ssc::InvalidArgument("--policy must be random or expert, got '" + policy + "'");
  }
  ssc::nn::SetNumThreads(1);
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<ssc::env::Env> env, ssc::env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
  const ssc::env::EnvSpec spec = env->spec();
  const int G = spec.goal.dim;
  env->Reset(0);
  if (!env->IsValidGoal(std::vector<float>(static_cast<size_t>(G), 0.f)).has_value()) {
    return ssc::FailedPrecondition("env '" + spec.name + "' cannot tell valid goals (IsValidGoal), which this bench counts");
  }
  if (policy == "expert" && !ssc::env::HasExpert(*env)) {
    return ssc::FailedPrecondition("env '" + spec.name + "' has no expert for --policy expert");
  }

  ssc::Config fit = cfg;
  for (const char* key : {"setter.loss_feasibility", "setter.loss_coverage", "setter.loss_desirability"}) {
    SSC_RETURN_IF_ERROR(fit.Set(key, "false"));
  }
  if (!fit.Bool("setter.loss_validity")) return ssc::InvalidArgument("bench_setter_validity fits by the validity loss: setter.loss_validity is off");
  const uint64_t seed = static_cast<uint64_t>(cfg.Int("experiment.seed"));
  SSC_ASSIGN_OR_RETURN(auto trainer, ssc::setter::SetterTrainer::Create(fit, ssc::models::SetterEnvSpec::Of(spec), seed));

  // Training and held-out episodes from disjoint seed streams.
  ssc::Rng play_rng(ssc::DeriveSeed(seed, 31));
  std::vector<ssc::setter::SetterExample> train, test;
  std::vector<uint64_t> test_seeds;
  int64_t achieved = 0;
  const double t_play = Now();
  for (int64_t i = 0; i < episodes; ++i) {
    SSC_ASSIGN_OR_RETURN(ssc::setter::SetterExample x, Play(*env, ssc::DeriveSeed(seed, 1000 + static_cast<uint64_t>(i)), policy == "expert", play_rng));
    achieved += x.has_achieved_goal;
    if (x.has_achieved_goal) train.push_back(std::move(x));
  }
  for (int64_t j = 0; j < heldout; ++j) {
    const uint64_t s = ssc::DeriveSeed(seed ^ 0x5eedULL, static_cast<uint64_t>(j));
    SSC_ASSIGN_OR_RETURN(ssc::setter::SetterExample x, Play(*env, s, policy == "expert", play_rng));
    test_seeds.push_back(s);
    test.push_back(std::move(x));
  }
  if (train.empty()) return ssc::FailedPrecondition("no training episode achieved a goal under --policy " + policy);
  std::fprintf(stderr, "bench_setter_validity: %lld episodes (%.1f s), %zu achieved a goal\n",
               static_cast<long long>(episodes), Now() - t_play, train.size());

  // The goals to judge: `samples` per held-out episode, conditioned on that episode (own) or on
  // the next one (shifted); the same z and f for both.
  const size_t H = test.size(), S = static_cast<size_t>(samples), N = H * S;
  std::vector<ssc::setter::SetterExample> own(N), shifted(N);
  for (size_t j = 0; j < H; ++j)
    for (size_t k = 0; k < S; ++k) {
      own[j * S + k] = test[j];
      shifted[j * S + k] = test[(j + 1) % H];
    }
  std::vector<float> achieved_goals, achieved_f;
  std::vector<ssc::setter::SetterExample> achieved_cond;
  for (const auto& x : test) {
    if (!x.has_achieved_goal) continue;
    achieved_goals.insert(achieved_goals.end(), x.achieved_goal.begin(), x.achieved_goal.end());
    achieved_f.push_back(0.5f);
    achieved_cond.push_back(x);
  }
  ssc::Rng eval_rng(ssc::DeriveSeed(seed, 77));
  // The share of goals[j * S + k] valid in held-out episode j.
  auto valid_share = [&](std::span<const float> goals) {
    int64_t valid = 0;
    for (size_t j = 0; j < H; ++j) {
      env->Reset(test_seeds[j]);
      for (size_t k = 0; k < S; ++k) valid += env->IsValidGoal(goals.subspan((j * S + k) * G, G)).value_or(false);
    }
    return static_cast<double>(valid) / static_cast<double>(N);
  };
  std::vector<float> uniform(N * G);
  for (size_t i = 0; i < N; ++i)
    for (int d = 0; d < G; ++d) uniform[i * G + d] = static_cast<float>(eval_rng.Uniform(spec.goal.low[d], spec.goal.high[d]));
  const double uniform_valid = valid_share(uniform);

  ssc::JsonObject curve;
  auto read = [&](int64_t step) {
    std::vector<float> z(N * G), f(N);
    for (float& v : z) v = static_cast<float>(eval_rng.Normal());
    for (float& v : f) v = static_cast<float>(eval_rng.Uniform());
    const std::vector<float> g_own = trainer->Generate(z, f, own);
    const std::vector<float> g_shifted = trainer->Generate(z, f, shifted);
    double log_p = 0;
    if (!achieved_f.empty()) {
      for (float v : trainer->LogProb(achieved_goals, achieved_f, achieved_cond)) log_p += v;
      log_p /= static_cast<double>(achieved_f.size());
    }
    double moved = 0;  // how far the goals move with the observation they are conditioned on
    for (size_t i = 0; i < g_own.size(); ++i) moved += std::abs(g_own[i] - g_shifted[i]);
    ssc::JsonObject row;
    row.Add("own_vs_shifted_abs", moved / static_cast<double>(g_own.size()));
    row.Add("valid_own", valid_share(g_own)).Add("valid_shifted", valid_share(g_shifted)).Add("heldout_log_p", log_p);
    std::fprintf(stderr, "bench_setter_validity: step %lld: %s\n", static_cast<long long>(step), row.Str().c_str());
    curve.Add(std::to_string(step), row);
  };

  const int B = trainer->options().batch_size;
  ssc::Rng batch_rng(ssc::DeriveSeed(seed, 5));
  std::vector<ssc::setter::SetterExample> batch(static_cast<size_t>(B));
  double train_s = 0;
  read(0);
  for (int64_t step = 1; step <= steps; ++step) {
    for (auto& x : batch) x = train[static_cast<size_t>(batch_rng.UniformInt(static_cast<int64_t>(train.size())))];
    const double a = Now();
    trainer->TrainSetter(batch);
    train_s += Now() - a;
    if (step % report_every == 0 || step == steps) read(step);
  }
  ssc::JsonObject o;
  o.Add("bench", "setter_validity").Add("config", flags.Get("config")).Add("env", spec.name)
      .Add("conditioning", cfg.Str("setter.conditioning")).Add("hidden", cfg.Int("setter.hidden"))
      .Add("policy", policy).Add("episodes", episodes).Add("achieved_share", static_cast<double>(achieved) / static_cast<double>(episodes))
      .Add("heldout", static_cast<int64_t>(H)).Add("samples", samples).Add("steps", steps)
      .Add("setter_ms", 1e3 * train_s / static_cast<double>(steps)).Add("uniform_valid", uniform_valid).Add("curve", curve);
  std::printf("%s\n", o.Str().c_str());
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  return ssc::process::Main(
      argc, argv,
      {"bench_setter_validity", "whether a conditioned setter learns goals valid in their own episode (validity loss alone)",
       [](ssc::Flags& f) {
         f.Value("steps", "3000", "setter steps");
         f.Value("report_every", "500", "read the held-out episodes every this many steps");
         f.Value("episodes", "20000", "training episodes (those that achieve a goal are trained on)");
         f.Value("heldout", "300", "held-out episodes the shares are measured on");
         f.Value("samples", "4", "setter goals per held-out episode");
         f.Value("policy", "random", "who plays the episodes: random (uniform actions) or expert (toward an oracle goal)");
       }},
      Run);
}
