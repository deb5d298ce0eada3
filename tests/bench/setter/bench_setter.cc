// Setter-learner step throughput: one replay sample (the batch's columns, gathered once) and
// SetterTrainer::Step (judge, [critic,] setter, the shared ResNet's one optimizer step) on
// synthetic episodes of an experiment config's goal space, one thread, no DDS. Prints one JSON
// line: steps/s and ms per step (sample included), and the sample's share.
//   bench_setter --config deploy/experiments/location/paper.yaml [--steps 200]
#include <chrono>
#include <cstdio>

#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/nn/nn.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_trainer.h"

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

ssc::Status Run(const ssc::Config& cfg, const ssc::Flags& flags) {
  SSC_ASSIGN_OR_RETURN(int64_t steps, ssc::ParseInt(flags.Get("steps")));
  if (steps < 1) return ssc::InvalidArgument("--steps must be >= 1");
  ssc::nn::SetNumThreads(1);
  SSC_ASSIGN_OR_RETURN(const ssc::env::EnvSpec spec, ssc::env::SpecOf(cfg.Str("env.name"), cfg.Map("env.params")));
  const ssc::models::SetterEnvSpec sspec = ssc::models::SetterEnvSpec::Of(spec);
  SSC_ASSIGN_OR_RETURN(auto trainer, ssc::setter::SetterTrainer::Create(cfg, sspec, 1));
  const int G = spec.goal.dim, B = trainer->options().batch_size;
  ssc::Rng rng(3);
  ssc::setter::SetterReplay replay(trainer->options().replay_capacity, trainer->batch_shape());
  for (int i = 0; i < 4 * B; ++i) {
    ssc::setter::SetterExample x;
    for (int d = 0; d < G; ++d) {
      const double lo = spec.goal.low[static_cast<size_t>(d)], hi = spec.goal.high[static_cast<size_t>(d)];
      x.goal.push_back(static_cast<float>(rng.Uniform(lo, hi)));
      x.achieved_goal.push_back(static_cast<float>(rng.Uniform(lo, hi)));
      x.desired_goal.push_back(static_cast<float>(rng.Uniform(lo, hi)));
    }
    x.success = rng.Uniform() < 0.5;
    x.has_achieved_goal = true;
    x.conditioning.assign(ssc::env::kConditioningSize, 0.5f);
    x.first_observation.assign(static_cast<size_t>(spec.obs_size()), 128);
    replay.Add(x);
  }
  for (int i = 0; i < 5; ++i) trainer->Step(replay.Sample(B, rng));  // warm-up: graph buffers, optimizer slots
  double sample_s = 0;
  const double t0 = Now();
  for (int64_t i = 0; i < steps; ++i) {
    const double a = Now();
    const ssc::setter::SetterBatch& batch = replay.Sample(B, rng);
    sample_s += Now() - a;
    trainer->Step(batch);
  }
  const double total = Now() - t0;
  ssc::JsonObject o;
  o.Add("bench", "setter").Add("config", flags.Get("config")).Add("goal_dim", G).Add("batch", B)
      .Add("steps", steps).Add("steps_per_s", static_cast<double>(steps) / total)
      .Add("ms_per_step", 1e3 * total / static_cast<double>(steps))
      .Add("sample_ms", 1e3 * sample_s / static_cast<double>(steps));
  std::printf("%s\n", o.Str().c_str());
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  return ssc::process::Main(argc, argv,
                            {"bench_setter", "setter-learner step throughput on synthetic episodes",
                             [](ssc::Flags& f) { f.Value("steps", "200", "timed steps"); }},
                            Run);
}
