// Env throughput on one core: random actions, Observe into a caller buffer every step,
// Reset + SetGoal (eval distribution) at every episode end. Prints one JSON line.
//   bench_env [--steps N]   (default 5,000,000 per env)
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "env/env.h"

namespace {

struct Figures {
  double steps_per_s = 0;
  double episodes = 0;
  uint64_t checksum = 0;  // keeps the compiler from dropping Observe
};

Figures Run(ssc::env::Env& env, int64_t steps) {
  const auto& spec = env.spec();
  std::vector<uint8_t> obs(spec.obs_size());
  std::vector<float> goal(spec.goal.dim);
  ssc::Rng rng(1), goal_rng(2);
  uint64_t seed = 0;
  Figures f;
  auto start_episode = [&] {
    env.Reset(seed++);
    env.SampleEvalGoal(goal_rng, goal);
    env.SetGoal(goal);
    ++f.episodes;
  };
  start_episode();
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < steps; ++i) {
    const auto r = env.Step(static_cast<int>(rng.Next() % static_cast<uint64_t>(spec.num_actions)));
    env.Observe(obs);
    f.checksum += obs[(i * 7) % obs.size()];
    if (r.done) start_episode();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.steps_per_s = static_cast<double>(steps) / s;
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int64_t steps = 5'000'000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
      steps = std::stoll(argv[++i]);
    } else {
      std::fprintf(stderr, "bench_env: error: unknown argument '%s' (usage: bench_env [--steps N])\n", argv[i]);
      return 2;
    }
  }
  ssc::JsonObject out;
  out.Add("bench", "env").Add("steps_per_env", steps).Add("observe_every_step", true);
  for (const auto& name : ssc::env::RegisteredEnvs()) {
    auto env = ssc::env::MakeEnv(name, {});
    if (!env.ok()) {
      std::fprintf(stderr, "bench_env: error: %s\n", env.status().message().c_str());
      return 1;
    }
    const Figures f = Run(**env, steps);
    ssc::JsonObject e;
    e.Add("steps_per_s", f.steps_per_s)
        .Add("mean_episode_steps", static_cast<double>(steps) / f.episodes)
        .Add("obs_bytes", (*env)->spec().obs_size())
        .Add("checksum", f.checksum);
    out.Add(name, e);
  }
  std::printf("%s\n", out.Str().c_str());
  return 0;
}
