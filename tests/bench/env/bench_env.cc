// Env throughput on one core: random actions, Observe into a caller buffer every step,
// Reset + SetGoal (eval distribution) at every episode end. Prints one JSON line.
//   bench_env [--steps N] [--room3d-steps M]   (default 5,000,000 per env; 20,000 per room3d case)
// The 3D room (physics and rendering included) is measured per task at 72x96 and 24x32, by wall
// clock and by the process's CPU time (on a shared machine the second is the one-core figure).
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "common/base/json.h"
#include "env/env.h"

namespace {

struct Figures {
  double steps_per_s = 0;
  double cpu_steps_per_s = 0;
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
  const std::clock_t c0 = std::clock();
  for (int64_t i = 0; i < steps; ++i) {
    const auto r = env.Step(static_cast<int>(rng.Next() % static_cast<uint64_t>(spec.num_actions)));
    env.Observe(obs);
    f.checksum += obs[(i * 7) % obs.size()];
    if (r.done) start_episode();
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.steps_per_s = static_cast<double>(steps) / s;
  f.cpu_steps_per_s = static_cast<double>(steps) / (static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  int64_t steps = 5'000'000, room_steps = 20'000;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--steps") == 0 && i + 1 < argc) {
      steps = std::stoll(argv[++i]);
    } else if (std::strcmp(argv[i], "--room3d-steps") == 0 && i + 1 < argc) {
      room_steps = std::stoll(argv[++i]);
    } else {
      std::fprintf(stderr, "bench_env: error: unknown argument '%s' (usage: bench_env [--steps N] [--room3d-steps M])\n",
                   argv[i]);
      return 2;
    }
  }
  ssc::JsonObject out;
  out.Add("bench", "env").Add("steps_per_env", steps).Add("room3d_steps", room_steps).Add("observe_every_step", true);
  // Every env at its defaults; the room once per task and resolution.
  struct Case {
    std::string label, name;
    std::map<std::string, std::string> params;
    int64_t steps;
  };
  std::vector<Case> cases;
  for (const auto& name : ssc::env::RegisteredEnvs()) {
    if (name != "room3d") {
      cases.push_back({name, name, {}, steps});
      continue;
    }
    for (const char* task : {"colour", "colour_pair", "recoloured", "location"})
      for (const auto& [h, w] : {std::pair{"72", "96"}, std::pair{"24", "32"}})
        cases.push_back({std::string("room3d_") + task + "_" + h + "x" + w, name,
                         {{"task", task}, {"height", h}, {"width", w}}, room_steps});
  }
  for (const Case& c : cases) {
    auto env = ssc::env::MakeEnv(c.name, c.params);
    if (!env.ok()) {
      std::fprintf(stderr, "bench_env: error: %s\n", env.status().message().c_str());
      return 1;
    }
    const Figures f = Run(**env, c.steps);
    ssc::JsonObject e;
    e.Add("steps_per_s", f.steps_per_s)
        .Add("cpu_steps_per_s", f.cpu_steps_per_s)
        .Add("mean_episode_steps", static_cast<double>(c.steps) / f.episodes)
        .Add("obs_bytes", (*env)->spec().obs_size())
        .Add("checksum", f.checksum);
    out.Add(c.label, e);
  }
  std::printf("%s\n", out.Str().c_str());
  return 0;
}
