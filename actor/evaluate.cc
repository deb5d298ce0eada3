#include "actor/evaluate.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "actor/actor.h"
#include "common/base/check.h"
#include "common/base/rng.h"
#include "env/env.h"

namespace ssc::actor {

namespace {

class Uniform final : public SolverPolicy {
 public:
  explicit Uniform(int num_actions) : num_actions_(num_actions) {}
  int state_size() const override { return 0; }
  int num_actions() const override { return num_actions_; }
  uint64_t layout_hash() const override { return 0; }
  size_t num_params() const override { return 0; }
  Status Load(std::span<const float> blob, uint64_t) override {
    return blob.empty() ? Status::Ok() : InvalidArgument("the uniform policy has no parameters");
  }
  void Step(std::span<const uint8_t>, std::span<const float>, std::span<const uint8_t>, std::span<float>,
            std::span<float> logits, std::span<float> values) override {
    std::fill(logits.begin(), logits.end(), 0.f);
    std::fill(values.begin(), values.end(), 0.f);
  }

 private:
  int num_actions_;
};

}  // namespace

std::unique_ptr<SolverPolicy> UniformPolicy(int num_actions) { return std::make_unique<Uniform>(num_actions); }

Result<EvalResult> EvaluateSolver(const Config& cfg, SolverPolicy& policy, int64_t episodes, uint64_t seed,
                                  EvalGoals which, double temperature) {
  if (episodes < 1) return InvalidArgument("need at least one eval episode");
  if (!(temperature >= 0.0) || !std::isfinite(temperature)) {
    return InvalidArgument("eval temperature must be finite and >= 0, got " + std::to_string(temperature));
  }
  SSC_ASSIGN_OR_RETURN(const ActorOptions options, ActorKeys().Read(cfg));
  const int K = static_cast<int>(std::min<int64_t>(options.num_envs, episodes));
  std::vector<std::unique_ptr<env::Env>> envs;
  for (int k = 0; k < K; ++k) {
    SSC_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> e, env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
    envs.push_back(std::move(e));
  }
  const env::EnvSpec spec = envs[0]->spec();
  if (which == EvalGoals::kValid) {
    // On a first episode of env 0 (every env is reset again before its episodes).
    Rng probe(0);
    std::vector<float> g(static_cast<size_t>(spec.goal.dim));
    envs[0]->Reset(0);
    if (!envs[0]->SampleValidGoal(probe, g)) {
      return FailedPrecondition("env '" + spec.name + "' has no valid (oracle) goals to evaluate on");
    }
  }
  const int O = spec.obs_size(), G = spec.goal.dim, A = spec.num_actions, S = policy.state_size();
  std::vector<uint8_t> obs(static_cast<size_t>(K) * O), start(static_cast<size_t>(K), 1), active(static_cast<size_t>(K), 0);
  std::vector<float> goals(static_cast<size_t>(K) * G), state(static_cast<size_t>(K) * S, 0.f);
  std::vector<float> logits(static_cast<size_t>(K) * A), values(static_cast<size_t>(K));
  std::vector<float> start_goal(static_cast<size_t>(K) * G, 0.f);
  std::vector<uint8_t> has_start(static_cast<size_t>(K), 0);
  Rng episode_rng(DeriveSeed(seed, 1)), action_rng(DeriveSeed(seed, 2));
  EvalResult r;
  r.goal_dim = G;
  bool every_start = true;
  int64_t started = 0;
  auto begin = [&](int k) {
    env::Env& e = *envs[static_cast<size_t>(k)];
    e.Reset(episode_rng.Next());
    std::span<float> g(goals.data() + static_cast<size_t>(k) * G, static_cast<size_t>(G));
    if (which == EvalGoals::kDesired) {
      e.SampleDesiredGoal(episode_rng, g);
    } else if (which == EvalGoals::kValid) {
      SSC_CHECK_MSG(e.SampleValidGoal(episode_rng, g), "env '" + spec.name + "' stopped providing valid goals");
    } else {
      e.SampleEvalGoal(episode_rng, g);
    }
    e.SetGoal(g);
    has_start[static_cast<size_t>(k)] =
        e.AchievedGoal({start_goal.data() + static_cast<size_t>(k) * G, static_cast<size_t>(G)}) ? 1 : 0;
    e.Observe({obs.data() + static_cast<size_t>(k) * O, static_cast<size_t>(O)});
    start[static_cast<size_t>(k)] = 1;
    active[static_cast<size_t>(k)] = 1;
    ++started;
  };
  for (int k = 0; k < K; ++k) begin(k);
  while (r.episodes < episodes) {
    policy.Step(obs, goals, start, state, logits, values);
    for (int k = 0; k < K; ++k) {
      if (!active[static_cast<size_t>(k)]) continue;
      env::Env& e = *envs[static_cast<size_t>(k)];
      const float* lg = logits.data() + static_cast<size_t>(k) * A;
      // One draw a step at every temperature, so the random stream advances alike.
      const int action = SampleAction({lg, static_cast<size_t>(A)}, action_rng.Uniform(), temperature);
      const env::StepResult s = e.Step(action);
      ++r.steps;
      start[static_cast<size_t>(k)] = 0;
      if (s.done) {
        const bool won = e.success();
        ++r.episodes;
        r.successes += won ? 1 : 0;
        const float* gk = goals.data() + static_cast<size_t>(k) * G;
        r.goals.insert(r.goals.end(), gk, gk + G);
        const float* sk = start_goal.data() + static_cast<size_t>(k) * G;
        r.starts.insert(r.starts.end(), sk, sk + G);
        every_start &= has_start[static_cast<size_t>(k)] != 0;
        r.succeeded.push_back(won ? 1 : 0);
        active[static_cast<size_t>(k)] = 0;
        if (started < episodes) begin(k);
      } else {
        e.Observe({obs.data() + static_cast<size_t>(k) * O, static_cast<size_t>(O)});
      }
    }
  }
  if (!every_start) r.starts.clear();
  return r;
}

}  // namespace ssc::actor
