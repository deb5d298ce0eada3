// Our environments behind a pipe, for a baseline written in another language (the PyTorch A2C
// process of torch_a2c.py): actor.num_envs environments of the config, stepped in lockstep as
// the actor steps its training slots (env::Env through the same calls, goals from the same
// registered goal source, actor.goal_source), one batch of actions in, one batch of
// observations out. The env cost is then the same for both sides; the pipe's is the
// baseline's own (a process a user drives from Python without bindings).
//
//   env_pipe --config CFG [--set key=value ...] [--seed 1]
//
// stdout: one JSON header line {"envs", "height", "width", "channels", "num_actions",
// "goal_dim", "goal_low", "goal_high", "obs_bytes"}, then one frame per step, binary, native
// byte order, each array over the K envs in env order:
//   obs uint8 [K, H, W, C] | goal float32 [K, G] | start uint8 [K] | reward float32 [K] | done uint8 [K]
// `start`: the observation begins an episode (the LSTM state is zeroed); `reward`/`done`: of
// the step that led to it (the first frame: 0). stdin: int32 [K] actions per step. At the end
// of stdin it prints {"steps", "episodes", "env_s"} to stderr (env_s: seconds inside the env
// and goal source calls, without the pipe) and exits 0.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

#include "actor/goal_source.h"
#include "common/base/config.h"
#include "common/base/flags.h"
#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/base/run_dir.h"
#include "common/models/setter_net.h"
#include "env/env.h"

namespace {

// false at the end of the input (or an error), after partial reads.
bool ReadAll(int fd, void* data, size_t n) {
  auto* p = static_cast<uint8_t*>(data);
  while (n > 0) {
    const ssize_t got = ::read(fd, p, n);
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    p += got;
    n -= static_cast<size_t>(got);
  }
  return true;
}

bool WriteAll(int fd, const void* data, size_t n) {
  const auto* p = static_cast<const uint8_t*>(data);
  while (n > 0) {
    const ssize_t put = ::write(fd, p, n);
    if (put < 0 && errno == EINTR) continue;
    if (put <= 0) return false;
    p += put;
    n -= static_cast<size_t>(put);
  }
  return true;
}

struct Slot {
  std::unique_ptr<ssc::env::Env> env;
  ssc::Rng rng;
  // What the actor keeps per episode (actor/actor.cc, Episode): filled by the same calls.
  std::vector<uint8_t> first_observation;
  std::vector<float> conditioning, desired, achieved;
};

ssc::Status Run(int argc, char** argv) {
  ssc::Flags flags("env_pipe", "the config's environments, stepped in batches over stdin/stdout");
  flags.Value("seed", "1", "episode seeds");
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  SSC_ASSIGN_OR_RETURN(ssc::Config cfg, flags.LoadConfig());
  SSC_ASSIGN_OR_RETURN(int64_t seed, ssc::ParseInt(flags.Get("seed")));
  const int k_envs = static_cast<int>(cfg.Int("actor.num_envs"));
  const double feasibility_power = cfg.Float("actor.feasibility_power");
  if (k_envs < 1) return ssc::InvalidArgument("actor.num_envs must be >= 1");

  std::vector<Slot> slots;
  for (int k = 0; k < k_envs; ++k) {
    SSC_ASSIGN_OR_RETURN(std::unique_ptr<ssc::env::Env> e, ssc::env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
    slots.push_back(Slot{std::move(e), ssc::Rng(ssc::DeriveSeed(static_cast<uint64_t>(seed), static_cast<uint64_t>(k) + 1)),
                         {}, {}, {}, {}});
  }
  const ssc::env::EnvSpec spec = slots[0].env->spec();
  const size_t K = static_cast<size_t>(k_envs), O = static_cast<size_t>(spec.obs_size()),
               G = static_cast<size_t>(spec.goal.dim);
  slots[0].env->Reset(0);
  // A goal source that needs the DDS runtime (the setter) is refused here: the baseline has none.
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<ssc::actor::GoalSource> goals,
                       ssc::actor::MakeGoalSource(cfg.Str("actor.goal_source"), *slots[0].env, {&cfg, nullptr}));

  std::vector<uint8_t> obs(K * O), start(K, 1), done(K, 0);
  std::vector<float> goal(K * G), reward(K, 0.f);
  std::vector<int32_t> actions(K);
  int64_t steps = 0, episodes = 0;

  const auto start_episode = [&](size_t k) {
    Slot& s = slots[k];
    s.env->Reset(s.rng.Next());
    const float f = ssc::models::SampleFeasibility(s.rng, feasibility_power);
    s.env->FirstObservation(s.first_observation);
    s.env->ConditioningObservation(s.conditioning);
    s.env->SampleDesiredGoal(s.rng, s.desired);
    const std::span<float> g(goal.data() + k * G, G);
    goals->Sample({*s.env, f, s.first_observation, s.conditioning}, s.rng, g);
    s.env->SetGoal(g);
    (void)s.env->IsValidGoal(g);  // the actor's valid-goal tally
    s.env->Observe(std::span<uint8_t>(obs.data() + k * O, O));
    start[k] = 1;
  };
  for (size_t k = 0; k < K; ++k) {
    Slot& s = slots[k];
    s.first_observation.resize(O);
    s.conditioning.resize(ssc::env::kConditioningSize);
    s.desired.resize(G);
    s.achieved.resize(G);
    start_episode(k);
  }

  const std::vector<double> low(spec.goal.low.begin(), spec.goal.low.end()),
      high(spec.goal.high.begin(), spec.goal.high.end());
  ssc::JsonObject header;
  header.Add("envs", k_envs)
      .Add("height", spec.height)
      .Add("width", spec.width)
      .Add("channels", spec.channels)
      .Add("num_actions", spec.num_actions)
      .Add("goal_dim", spec.goal.dim)
      .Add("goal_low", low)
      .Add("goal_high", high)
      .Add("obs_bytes", static_cast<int64_t>(O));
  const std::string line = header.Str() + "\n";
  // The frame as one buffer: one write per step.
  std::vector<uint8_t> frame(K * O + K * G * sizeof(float) + K + K * sizeof(float) + K);
  const auto send = [&] {
    uint8_t* p = frame.data();
    const auto put = [&p](const void* src, size_t n) {
      std::memcpy(p, src, n);
      p += n;
    };
    put(obs.data(), obs.size());
    put(goal.data(), goal.size() * sizeof(float));
    put(start.data(), start.size());
    put(reward.data(), reward.size() * sizeof(float));
    put(done.data(), done.size());
    return WriteAll(STDOUT_FILENO, frame.data(), frame.size());
  };
  if (!WriteAll(STDOUT_FILENO, line.data(), line.size()) || !send()) return ssc::Unavailable("stdout closed");

  double env_s = 0.0;
  while (ReadAll(STDIN_FILENO, actions.data(), actions.size() * sizeof(int32_t))) {
    const double t0 = ssc::MonotonicSeconds();
    for (size_t k = 0; k < K; ++k) {
      Slot& s = slots[k];
      const int a = actions[k];
      if (a < 0 || a >= spec.num_actions) {
        return ssc::InvalidArgument("action " + std::to_string(a) + " of env " + std::to_string(k) + " outside [0, " +
                                    std::to_string(spec.num_actions) + ")");
      }
      const ssc::env::StepResult r = s.env->Step(a);
      ++steps;
      reward[k] = r.reward;
      done[k] = r.done ? 1 : 0;
      if (r.done) {
        // The actor's episode end: achieved goal and success for its episode result.
        (void)s.env->AchievedGoal(s.achieved);
        (void)s.env->success();
        ++episodes;
        start_episode(k);
      } else {
        s.env->Observe(std::span<uint8_t>(obs.data() + k * O, O));
        start[k] = 0;
      }
    }
    env_s += ssc::MonotonicSeconds() - t0;
    if (!send()) return ssc::Unavailable("stdout closed");
  }
  ssc::JsonObject stats;
  stats.Add("steps", steps).Add("episodes", episodes).Add("env_s", env_s);
  std::fprintf(stderr, "%s\n", stats.Str().c_str());
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) { return ssc::ExitWithError("env_pipe", Run(argc, argv)); }
