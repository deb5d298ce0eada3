// The learner alone, in-process: SolverTrainer updates on batches of the real shape
// (actor.unroll_length x learner.batch_size, the config's env and solver net), with no DDS and
// no other process competing for the cores. Each update does what solver_learner does per
// batch: B SetColumn copies into the batch, then one V-trace update. The trajectories are
// real env frames (random actions, oracle goals, uniform behaviour logits) recorded by the
// actor's UnrollBuffer once before timing. Thread budget: learner.threads
// (nn::SetNumThreads), as solver_learner.
// Prints one JSON line: {"bench":"learner_alone","frames_per_s":..,...}.
//
//   bench_learner_alone --config CFG [--set key=value ...] [--updates 300] [--warmup 20] [--seed 1]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "actor/unroll.h"
#include "common/base/config.h"
#include "common/base/flags.h"
#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/base/run_dir.h"
#include "common/models/solver_net.h"
#include "common/nn/nn.h"
#include "env/env.h"
#include "solver_learner/batch.h"
#include "solver_learner/trainer.h"

namespace {

using ssc::actor::UnrollBuffer;
using ssc::solver::BatchShape;

// `count` consecutive unrolls of T steps from one env with random actions, oracle goals and
// uniform behaviour logits (a new episode, with a new goal, whenever one ends), each recorded
// into its own UnrollBuffer as an actor records them.
ssc::Result<std::vector<UnrollBuffer>> MakeTrajectories(const ssc::Config& cfg, const BatchShape& s, int count,
                                                        uint64_t seed) {
  SSC_ASSIGN_OR_RETURN(auto env, ssc::env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
  ssc::Rng rng(seed);
  std::vector<float> goal(static_cast<size_t>(s.goal_dim));
  const std::vector<float> logits(static_cast<size_t>(s.num_actions), 0.f);
  uint64_t episode = 0;
  auto new_episode = [&] {
    env->Reset(ssc::DeriveSeed(seed, ++episode));
    if (!env->SampleValidGoal(rng, goal)) env->SampleEvalGoal(rng, goal);
    env->SetGoal(goal);
  };
  new_episode();
  bool start = true;
  std::vector<UnrollBuffer> out;
  out.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    UnrollBuffer& u = out.emplace_back(s);
    u.policy_version = 0;
    for (int t = 0; t <= s.unroll_length; ++t) {
      env->Observe(u.ObsSlot(t));
      u.SetEpisodeStart(t, start);
      std::copy(goal.begin(), goal.end(), u.GoalSlot(t).begin());
      if (t == s.unroll_length) break;  // the bootstrap frame is the next unroll's first
      const int a = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(s.num_actions)));
      const ssc::env::StepResult r = env->Step(a);
      u.RecordStep(a, r.reward, r.done ? 0.f : 1.f, r.truncated, logits);
      start = r.done;
      if (r.done) new_episode();
    }
  }
  return out;
}

ssc::Status Run(int argc, char** argv) {
  ssc::Flags flags("bench_learner_alone", "SolverTrainer updates on in-process batches (no DDS)");
  flags.Value("updates", "300", "timed updates")
      .Value("warmup", "20", "untimed updates first")
      .Value("seed", "1", "trajectory and parameter seed");
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  SSC_ASSIGN_OR_RETURN(ssc::Config cfg, flags.LoadConfig());
  SSC_ASSIGN_OR_RETURN(int64_t updates, ssc::ParseInt(flags.Get("updates")));
  SSC_ASSIGN_OR_RETURN(int64_t warmup, ssc::ParseInt(flags.Get("warmup")));
  SSC_ASSIGN_OR_RETURN(int64_t seed, ssc::ParseInt(flags.Get("seed")));
  if (updates < 1) return ssc::InvalidArgument("--updates must be >= 1");
  if (warmup < 0) return ssc::InvalidArgument("--warmup must be >= 0");
  const int threads = static_cast<int>(std::max<int64_t>(1, cfg.Int("learner.threads")));
  ssc::nn::SetNumThreads(threads);

  SSC_ASSIGN_OR_RETURN(auto probe, ssc::env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
  const ssc::env::EnvSpec spec = probe->spec();
  SSC_ASSIGN_OR_RETURN(ssc::models::SolverNetConfig net_config,
                       ssc::models::SolverNetConfig::FromConfig(cfg, spec.height, spec.width, spec.channels,
                                                                spec.num_actions, spec.goal.dim, spec.goal.low,
                                                                spec.goal.high));
  SSC_ASSIGN_OR_RETURN(ssc::solver::TrainerOptions options, ssc::solver::TrainerOptions::FromConfig(cfg));
  ssc::solver::SolverTrainer trainer(net_config, options, static_cast<uint64_t>(seed));
  const BatchShape shape{{.unroll_length = static_cast<int>(cfg.Int("actor.unroll_length")),
                          .height = spec.height,
                          .width = spec.width,
                          .channels = spec.channels,
                          .num_actions = spec.num_actions,
                          .goal_dim = spec.goal.dim,
                          .state_size = trainer.net().state_size()},
                         static_cast<int>(cfg.Int("learner.batch_size"))};
  if (shape.unroll_length < 1 || shape.batch_size < 1) {
    return ssc::InvalidArgument("actor.unroll_length and learner.batch_size must be >= 1");
  }
  // A pool of 4 batches' worth of trajectories, cycled (so consecutive batches differ).
  const int pool = 4 * shape.batch_size;
  SSC_ASSIGN_OR_RETURN(std::vector<UnrollBuffer> trajectories,
                       MakeTrajectories(cfg, shape, pool, static_cast<uint64_t>(seed)));
  ssc::solver::TrajectoryBatch batch(shape);
  int next = 0;
  auto update = [&] {
    for (int b = 0; b < shape.batch_size; ++b) {
      batch.SetColumn(b, trajectories[static_cast<size_t>(next)].view());
      next = (next + 1) % pool;
    }
    return trainer.Update(batch);
  };
  for (int64_t i = 0; i < warmup; ++i) update();
  const double t0 = ssc::MonotonicSeconds();
  float loss = 0.f;
  for (int64_t i = 0; i < updates; ++i) loss = update().total_loss;
  const double dt = ssc::MonotonicSeconds() - t0;
  if (!std::isfinite(loss)) return ssc::Internal("non-finite loss in the benchmark's updates");
  const double frames = static_cast<double>(updates) * shape.unroll_length * shape.batch_size;
  ssc::JsonObject o;
  o.Add("bench", "learner_alone")
      .Add("env", spec.name)
      .Add("unroll_length", shape.unroll_length)
      .Add("batch_size", shape.batch_size)
      .Add("threads", threads)
      .Add("parameters", static_cast<int64_t>(trainer.store().num_floats()))
      .Add("updates", updates)
      .Add("seconds", dt)
      .Add("updates_per_s", static_cast<double>(updates) / dt)
      .Add("frames_per_s", frames / dt);
  std::printf("%s\n", o.Str().c_str());
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) { return ssc::ExitWithError("bench_learner_alone", Run(argc, argv)); }
