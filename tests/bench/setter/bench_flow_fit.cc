// How closely a setter flow of a given size can follow the 2D location room: the flow of an
// experiment config (setter.blocks / hidden / highway_layers, ...) trained by the validity loss
// alone on achieved goals drawn uniformly from the room's cells (what an oracle's solver ends
// on once it succeeds everywhere), then read on the density grid. One thread, no DDS. Prints
// one JSON line: ms per setter step and, at a few steps along the way and for f = 0.5 and 0.75,
// the mass inside the room and each room cell's mass relative to the uniform law on the room
// (the oracle's): its minimum, its mean absolute deviation from 1, and its mean over the six
// cells at the arms' ends, also divided by the mass inside the room (the ends against the
// room's average cell, whatever share leaves the room). Masses are sums over the density grid
// (setter.density_grid per box side), so they are good to about 0.05.
//   bench_flow_fit --config deploy/experiments/location/paper.yaml [--set setter.hidden=64] [--steps 4000]
// Other losses the config switches on (coverage, the entropy floor) stay on, so the probe
// can also show what they cost the fit; feasibility is off (there is no solver to judge).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/nn/nn.h"
#include "common/process/process.h"
#include "env/env_spec.h"
#include "env/location2d/location2d.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_trainer.h"

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Fit {
  double in_room = 0, min_ratio = std::numeric_limits<double>::infinity(), ends_ratio = 0, mean_abs_dev = 0;
};

// Mass per room cell from an n x n density grid over the box [0, size]^2 (n a multiple of size).
Fit ReadGrid(std::span<const float> p, int n, int size, const std::vector<std::pair<int, int>>& cells,
             const std::vector<std::pair<int, int>>& ends) {
  const int per = n / size;
  const double area = (static_cast<double>(size) / n) * (static_cast<double>(size) / n);
  auto cell_mass = [&](int cx, int cy) {
    double m = 0;
    for (int iy = cy * per; iy < (cy + 1) * per; ++iy)
      for (int ix = cx * per; ix < (cx + 1) * per; ++ix) m += p[static_cast<size_t>(iy) * static_cast<size_t>(n) + static_cast<size_t>(ix)];
    return m * area;
  };
  Fit fit;
  const double uniform = 1.0 / static_cast<double>(cells.size());
  for (const auto& [x, y] : cells) {
    const double r = cell_mass(x, y) / uniform;
    fit.in_room += r * uniform;
    fit.min_ratio = std::min(fit.min_ratio, r);
    fit.mean_abs_dev += std::abs(r - 1.0) / static_cast<double>(cells.size());
  }
  for (const auto& [x, y] : ends) fit.ends_ratio += cell_mass(x, y) / uniform / static_cast<double>(ends.size());
  return fit;
}

ssc::Status Run(const ssc::Config& cfg, const ssc::Flags& flags) {
  SSC_ASSIGN_OR_RETURN(int64_t steps, ssc::ParseInt(flags.Get("steps")));
  SSC_ASSIGN_OR_RETURN(int64_t report_every, ssc::ParseInt(flags.Get("report_every")));
  if (steps < 1 || report_every < 1) return ssc::InvalidArgument("--steps and --report_every must be >= 1");
  if (cfg.Str("env.name") != "location2d")
    return ssc::InvalidArgument("bench_flow_fit reads the location2d room, the config's env is '" + cfg.Str("env.name") + "'");
  ssc::nn::SetNumThreads(1);
  SSC_ASSIGN_OR_RETURN(const ssc::env::EnvSpec spec, ssc::env::SpecOf(cfg.Str("env.name"), cfg.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(const ssc::env::EnvParams params, ssc::env::ResolveEnvParams(cfg.Str("env.name"), cfg.Map("env.params")));
  SSC_ASSIGN_OR_RETURN(const ssc::env::Location2dConfig lcfg, ssc::env::Location2dConfig::FromParams(params));
  const ssc::env::Location2dEnv room(lcfg);
  const auto& cells = room.room_cells();
  const int size = room.box_size();
  // The six cells at the ends of the L's arms, where the setter's solver fails last on this
  // room (measured with the curriculum bench): the two corners of each arm's end and the cell beside the outer one.
  const int r = lcfg.room, h = lcfg.room / 2;
  if (h < 2) return ssc::InvalidArgument("bench_flow_fit needs env.params.room >= 4 (the arms' ends), got " + std::to_string(r));
  const std::vector<std::pair<int, int>> ends = {{0, r - 1}, {h - 2, r - 1}, {h - 1, r - 1},
                                                 {r - 1, 0}, {r - 1, h - 2}, {r - 1, h - 1}};

  const ssc::models::SetterEnvSpec sspec = ssc::models::SetterEnvSpec::Of(spec);
  SSC_ASSIGN_OR_RETURN(ssc::models::SetterNetConfig net, ssc::models::SetterNetConfig::FromConfig(cfg, sspec));
  SSC_ASSIGN_OR_RETURN(ssc::models::JudgeConfig judge, ssc::models::JudgeConfig::FromConfig(cfg, net.goal_dim(), net.feature_dim()));
  SSC_ASSIGN_OR_RETURN(ssc::setter::SetterOptions options, ssc::setter::SetterOptions::FromConfig(cfg));
  options.terms.At("feasibility").on = false;
  options.terms.At("desirability").on = false;
  if (!options.terms.At("validity").on) return ssc::InvalidArgument("bench_flow_fit fits by the validity loss: setter.loss_validity is off");
  ssc::setter::SetterTrainer trainer(net, judge, options, static_cast<uint64_t>(cfg.Int("experiment.seed")));
  const int grid = static_cast<int>(cfg.Int("setter.density_grid"));
  if (grid % size != 0) return ssc::InvalidArgument("setter.density_grid must be a multiple of the box size");

  ssc::Rng rng(static_cast<uint64_t>(cfg.Int("experiment.seed")) + 17);
  const int B = options.batch_size;
  std::vector<ssc::setter::SetterExample> batch(static_cast<size_t>(B));
  ssc::JsonObject curve;  // step -> the fit at that step
  double train_s = 0;
  const std::vector<float> fs = {0.5f, 0.75f};
  constexpr const char* kFNames[] = {"f0.5", "f0.75"};  // the JSON keys of fs
  for (int64_t step = 1; step <= steps; ++step) {
    for (auto& x : batch) {
      const auto& [cx, cy] = cells[static_cast<size_t>(rng.UniformInt(static_cast<int64_t>(cells.size())))];
      x.goal = {static_cast<float>(cx) + 0.5f, static_cast<float>(cy) + 0.5f};
      x.achieved_goal = x.goal;
      x.has_achieved_goal = true;
      x.success = true;
      x.feasibility = rng.UniformF();
    }
    const double a = Now();
    trainer.TrainSetter(batch);
    train_s += Now() - a;
    if (step % report_every == 0 || step == steps) {
      SSC_ASSIGN_OR_RETURN(const std::vector<float> p, trainer.DensityGrid(grid, fs, nullptr));
      ssc::JsonObject row;
      for (size_t k = 0; k < fs.size(); ++k) {
        const size_t per_f = static_cast<size_t>(grid) * static_cast<size_t>(grid);
        const Fit fit = ReadGrid(std::span<const float>(p).subspan(k * per_f, per_f), grid, size, cells, ends);
        ssc::JsonObject o;
        o.Add("in_room", fit.in_room).Add("min_cell", fit.min_ratio).Add("ends", fit.ends_ratio)
            .Add("ends_of_room_mean", fit.ends_ratio / fit.in_room).Add("mean_abs_dev", fit.mean_abs_dev);
        row.Add(kFNames[k], o);
      }
      curve.Add(std::to_string(step), row);
    }
  }
  ssc::JsonObject o;
  o.Add("bench", "flow_fit").Add("config", flags.Get("config")).Add("blocks", net.flow.blocks).Add("hidden", net.flow.hidden)
      .Add("highway_layers", net.flow.highway_layers).Add("coverage", options.terms.At("coverage").on)
      .Add("steps", steps).Add("setter_ms", 1e3 * train_s / static_cast<double>(steps)).Add("curve", curve);
  std::printf("%s\n", o.Str().c_str());
  return ssc::Status::Ok();
}

}  // namespace

int main(int argc, char** argv) {
  return ssc::process::Main(argc, argv,
                            {"bench_flow_fit", "how closely a setter flow follows the location2d room (validity loss alone)",
                             [](ssc::Flags& f) {
                               f.Value("steps", "4000", "setter steps");
                               f.Value("report_every", "1000", "read the density grid every this many steps");
                             }},
                            Run);
}
