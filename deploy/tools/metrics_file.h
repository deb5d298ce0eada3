// Reads metrics JSON lines (runs/<name>/<process>.metrics.jsonl) into flat numeric records:
// nested objects flatten to dotted keys ("success.oracle"), strings/arrays/null are skipped.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "common/base/status.h"

namespace ssc::plot {

using Record = std::map<std::string, double>;

// Parses one JSON object line (nlohmann::json). A malformed line is an error naming the column.
Result<Record> ParseMetricsLine(std::string_view line);

// Every line of a file; a malformed line is an error naming file and line number, except a
// truncated last line (a process killed mid-write: the parse ran into the end of the line),
// which is skipped. A complete but malformed last line is an error too.
Result<std::vector<Record>> ReadMetricsFile(const std::string& path);

// A metrics file gathers every start of a process (a fresh run restarts its counters; a
// --resume continues them). Keeps the records from the last point where `xkey` went back.
void KeepNewestRun(std::vector<Record>& records, const std::string& xkey);

// The x axis when none is asked for: "frames" (env steps, what runs are compared by) if a
// record of every file carries it, else "updates" (learner steps), with `note` naming the
// files without frames ("" when every file has them).
std::string DefaultXKey(const std::vector<std::vector<Record>>& files, const std::vector<std::string>& names,
                        std::string* note);

// One curve, (x, y) points with x increasing.
struct Curve {
  std::vector<double> x, y;
};

// Several runs of one condition (one curve per seed) as one line and its spread: on the union of
// the runs' x values inside the span every run covers (from the largest first x to the smallest
// last x), each run linearly interpolated; the mean over runs and the lowest and highest run.
// Runs whose x do not overlap give an empty result; one run gives itself with lo = hi = y.
struct Spread {
  std::vector<double> x, mean, lo, hi;
};
Spread AcrossRuns(const std::vector<Curve>& runs);

}  // namespace ssc::plot
