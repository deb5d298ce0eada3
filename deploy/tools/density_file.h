// Reads the setter learner's density snapshots (runs/<name>/setter_density.jsonl): one JSON
// line per snapshot of p(g | f) on an n x n grid over a 2-D goal box, for a few f.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace ssc::plot {

struct DensitySnapshot {
  int64_t step = 0, received = 0;
  int n = 0;
  std::vector<double> low, high;
  std::vector<std::string> fs;              // "f025", ...
  std::vector<std::vector<double>> density;  // per f: n*n, row-major from (low0, low1)
};

// Every snapshot of the file. A malformed line is an error naming file and line, except a last
// line still being written (or cut by a kill), which is skipped. No snapshot at all is an error.
Result<std::vector<DensitySnapshot>> ReadDensityFile(const std::string& path);

// The file gathers every start of the setter learner in the run directory. Within one run
// (resumed or not) the snapshots' steps strictly increase; a step at or below the one before
// starts another run. Keeps the newest run; returns how many snapshots it dropped.
size_t KeepNewestDensityRun(std::vector<DensitySnapshot>& snaps);

}  // namespace ssc::plot
