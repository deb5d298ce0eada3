// plot_curriculum: the setter's curriculum from runs/<name>/setter_density.jsonl (the
// setter_learner's density snapshots p(g | f) over a 2-D goal box): a heat map per snapshot
// (columns: points of training) and per feasibility (rows: f = 0.25, 0.5, 0.75), with the
// env's valid region outlined (paper appendix A, the supplementary curriculum figure), plus
// per-snapshot statistics as JSON lines on stdout (--stats):
//   valid_fraction.fXXX   setter mass on valid cells (location2d: the L-shaped room)
//   covered_cells.fXXX    valid cells holding more than --min-mass of the setter's mass
//   valid_cells           how many cells are valid
// Cells are the --cells x --cells blocks of the goal box (location2d: its unit grid cells).
// The valid region comes from the env's oracle (SampleValidGoal), so any 2-D env with an
// oracle works.
//
//   plot_curriculum --config CFG runs/<name>/setter_density.jsonl --out curriculum.png
//                   [--columns 5] [--cells 16] [--min-mass 0.002] [--stats] [--all-runs]
// Only the newest run in the file is used (the snapshots after the last point where the step
// went back: a setter_learner started again without --resume) unless --all-runs.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/flags.h"
#include "common/base/rng.h"
#include "deploy/tools/density_file.h"
#include "env/env.h"

namespace ssc::plot {
namespace {

// Valid cells of the cells x cells blocks of the goal box: those the env's oracle lands in.
Result<std::vector<uint8_t>> ValidCells(const Config& cfg, int cells, const std::vector<double>& low,
                                        const std::vector<double>& high) {
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> e, env::MakeEnv(cfg.Str("env.name"), cfg.Map("env.params")));
  if (e->spec().goal.dim != 2) return InvalidArgument("env '" + e->spec().name + "' does not have 2-D goals");
  std::vector<uint8_t> valid(static_cast<size_t>(cells) * static_cast<size_t>(cells), 0);
  Rng rng(12345);
  std::vector<float> g(2);
  // Episodes may differ (a layout per seed): the union over a few episodes.
  for (int episode = 0; episode < 8; ++episode) {
    e->Reset(static_cast<uint64_t>(episode) + 1);
    for (int i = 0; i < 20000; ++i) {
      if (!e->SampleValidGoal(rng, g)) return FailedPrecondition("env '" + e->spec().name + "' has no oracle goals");
      const int cx = std::clamp(static_cast<int>((g[0] - low[0]) / (high[0] - low[0]) * cells), 0, cells - 1);
      const int cy = std::clamp(static_cast<int>((g[1] - low[1]) / (high[1] - low[1]) * cells), 0, cells - 1);
      valid[static_cast<size_t>(cy) * static_cast<size_t>(cells) + static_cast<size_t>(cx)] = 1;
    }
  }
  return valid;
}

// Setter mass per cell of a cells x cells partition (density n x n, n a multiple of cells).
std::vector<double> CellMass(const DensitySnapshot& s, size_t k, int cells) {
  const double area = (s.high[0] - s.low[0]) * (s.high[1] - s.low[1]) / (static_cast<double>(s.n) * s.n);
  std::vector<double> mass(static_cast<size_t>(cells) * static_cast<size_t>(cells), 0.0);
  for (int iy = 0; iy < s.n; ++iy) {
    for (int ix = 0; ix < s.n; ++ix) {
      const int cx = ix * cells / s.n, cy = iy * cells / s.n;
      mass[static_cast<size_t>(cy) * static_cast<size_t>(cells) + static_cast<size_t>(cx)] +=
          s.density[k][static_cast<size_t>(iy) * static_cast<size_t>(s.n) + static_cast<size_t>(ix)] * area;
    }
  }
  return mass;
}

cv::Mat HeatMap(const DensitySnapshot& s, size_t k, int cells, const std::vector<uint8_t>& valid, int px) {
  // Mass per density cell, shown on a square root scale so the spread is visible.
  double peak = 0.0;
  for (double v : s.density[k]) peak = std::max(peak, v);
  cv::Mat gray(s.n, s.n, CV_8UC1);
  for (int iy = 0; iy < s.n; ++iy) {
    for (int ix = 0; ix < s.n; ++ix) {
      const double v = s.density[k][static_cast<size_t>(iy) * static_cast<size_t>(s.n) + static_cast<size_t>(ix)];
      // Image row 0 is the top: goal y grows upwards.
      gray.at<uint8_t>(s.n - 1 - iy, ix) = static_cast<uint8_t>(peak > 0 ? 255.0 * std::sqrt(v / peak) : 0.0);
    }
  }
  cv::Mat big, color;
  cv::resize(gray, big, cv::Size(px, px), 0, 0, cv::INTER_NEAREST);
  cv::applyColorMap(big, color, cv::COLORMAP_VIRIDIS);
  // The valid region's outline: edges between a valid cell and an invalid one (or the border).
  const double c = static_cast<double>(px) / cells;
  auto is_valid = [&](int x, int y) {
    return x >= 0 && y >= 0 && x < cells && y < cells && valid[static_cast<size_t>(y) * cells + static_cast<size_t>(x)];
  };
  const cv::Scalar white(255, 255, 255);
  for (int y = 0; y < cells; ++y) {
    for (int x = 0; x < cells; ++x) {
      if (!is_valid(x, y)) continue;
      const int x0 = static_cast<int>(x * c), x1 = static_cast<int>((x + 1) * c);
      const int y0 = static_cast<int>(px - (y + 1) * c), y1 = static_cast<int>(px - y * c);
      if (!is_valid(x - 1, y)) cv::line(color, {x0, y0}, {x0, y1}, white, 2);
      if (!is_valid(x + 1, y)) cv::line(color, {x1, y0}, {x1, y1}, white, 2);
      if (!is_valid(x, y - 1)) cv::line(color, {x0, y1}, {x1, y1}, white, 2);
      if (!is_valid(x, y + 1)) cv::line(color, {x0, y0}, {x1, y0}, white, 2);
    }
  }
  return color;
}

Status Run(const Config& cfg, const Flags& flags) {
  if (flags.positional().size() != 1) return InvalidArgument("expected one setter_density.jsonl file (see --help)");
  SSC_ASSIGN_OR_RETURN(std::vector<DensitySnapshot> snaps, ReadDensityFile(flags.positional()[0]));
  if (!flags.Has("all-runs")) {
    if (const size_t dropped = KeepNewestDensityRun(snaps); dropped > 0)
      std::fprintf(stderr, "plot_curriculum: %zu snapshots of earlier setter_learner runs in '%s' left out (--all-runs keeps them)\n",
                   dropped, flags.positional()[0].c_str());
  }
  SSC_ASSIGN_OR_RETURN(int64_t cells64, ParseInt(flags.Get("cells")));
  SSC_ASSIGN_OR_RETURN(int64_t columns64, ParseInt(flags.Get("columns")));
  SSC_ASSIGN_OR_RETURN(double min_mass, ParseFloat(flags.Get("min-mass")));
  const int cells = static_cast<int>(cells64), columns = static_cast<int>(columns64);
  if (cells < 1 || snaps[0].n % cells != 0) {
    return InvalidArgument("--cells " + std::to_string(cells) + " must divide the density grid (" +
                           std::to_string(snaps[0].n) + ")");
  }
  if (columns < 1) return InvalidArgument("--columns must be >= 1");
  SSC_ASSIGN_OR_RETURN(std::vector<uint8_t> valid, ValidCells(cfg, cells, snaps[0].low, snaps[0].high));
  const int valid_cells = static_cast<int>(std::count(valid.begin(), valid.end(), 1));

  if (flags.Has("stats")) {
    for (const DensitySnapshot& s : snaps) {
      nlohmann::json j = {{"step", s.step}, {"received", s.received}, {"valid_cells", valid_cells}};
      for (size_t k = 0; k < s.fs.size(); ++k) {
        const std::vector<double> mass = CellMass(s, k, cells);
        double in = 0.0, total = 0.0;
        int covered = 0;
        for (size_t i = 0; i < mass.size(); ++i) {
          total += mass[i];
          if (valid[i]) {
            in += mass[i];
            covered += mass[i] > min_mass ? 1 : 0;
          }
        }
        j["valid_fraction"][s.fs[k]] = total > 0 ? in / total : 0.0;
        j["covered_cells"][s.fs[k]] = covered;
        j["grid_mass"][s.fs[k]] = total;  // ~1 when the grid resolves the density
      }
      std::printf("%s\n", j.dump().c_str());
    }
  }

  const std::string out = flags.Get("out");
  if (out.empty()) return Status::Ok();
  // Columns: evenly spaced snapshots from the first to the last.
  std::vector<size_t> picks;
  const int cols = std::min<int>(columns, static_cast<int>(snaps.size()));
  for (int c = 0; c < cols; ++c) {
    picks.push_back(cols == 1 ? snaps.size() - 1 : static_cast<size_t>(c) * (snaps.size() - 1) / (cols - 1));
  }
  constexpr int kPx = 200, kPad = 10, kTop = 30, kLeft = 70;
  const int rows = static_cast<int>(snaps[0].fs.size());
  cv::Mat canvas(kTop + rows * (kPx + kPad), kLeft + cols * (kPx + kPad), CV_8UC3, cv::Scalar(255, 255, 255));
  for (int c = 0; c < cols; ++c) {
    const DensitySnapshot& s = snaps[picks[static_cast<size_t>(c)]];
    cv::putText(canvas, "step " + std::to_string(s.step), {kLeft + c * (kPx + kPad) + 40, 20},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    for (int r = 0; r < rows; ++r) {
      cv::Mat tile = HeatMap(s, static_cast<size_t>(r), cells, valid, kPx);
      tile.copyTo(canvas(cv::Rect(kLeft + c * (kPx + kPad), kTop + r * (kPx + kPad), kPx, kPx)));
    }
  }
  for (int r = 0; r < rows; ++r) {
    const std::string f = snaps[0].fs[static_cast<size_t>(r)];  // "f025" -> "f=0.25"
    const std::string label = f.size() == 4 ? "f=" + f.substr(1, 1) + "." + f.substr(2) : f;
    cv::putText(canvas, label, {6, kTop + r * (kPx + kPad) + kPx / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  if (!cv::imwrite(out, canvas)) return Unavailable("cannot write '" + out + "'");
  std::fprintf(stderr, "plot_curriculum: wrote %s (%d snapshots of %zu)\n", out.c_str(), cols, snaps.size());
  return Status::Ok();
}

}  // namespace
}  // namespace ssc::plot

int main(int argc, char** argv) {
  // The config only names the env whose valid region is outlined: read with common/base's
  // flags and config, not the process runtime (a plot tool never starts DDS).
  ssc::Flags f("plot_curriculum", "heat maps of the setter's density over training, with the valid region outlined");
  f.AllowPositional();
  f.Value("out", "", "PNG to write (empty: none)");
  f.Value("columns", "5", "snapshots shown, evenly spaced over training");
  f.Value("cells", "16", "cells per side of the goal box for the outline and the statistics");
  f.Value("min-mass", "0.002", "a valid cell counts as covered above this much of the setter's mass");
  f.Switch("stats", "print per-snapshot statistics as JSON lines");
  f.Switch("all-runs", "use every run appended to the file, not only the newest");
  if (ssc::Status s = f.Parse(argc, argv); !s.ok()) return ssc::ExitWithError("plot_curriculum", s);
  ssc::Result<ssc::Config> cfg = f.LoadConfig();
  if (!cfg.ok()) return ssc::ExitWithError("plot_curriculum", cfg.status());
  return ssc::ExitWithError("plot_curriculum", ssc::plot::Run(*cfg, f));
}
