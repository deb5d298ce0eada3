// An experiment name maps to runs/<name>/: one log and one metrics file (JSON lines) per
// process, checkpoints, plots, the effective config.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "common/base/config.h"
#include "common/base/json.h"
#include "common/base/status.h"

namespace ssc {

class RunDir {
 public:
  // Creates runs/<experiment.name>/ (and checkpoints/) if needed.
  static Result<RunDir> Open(const Config& cfg);
  const std::string& path() const { return path_; }
  std::string LogPath(const std::string& process) const { return path_ + "/" + process + ".log"; }
  std::string MetricsPath(const std::string& process) const { return path_ + "/" + process + ".metrics.jsonl"; }
  std::string CheckpointDir() const { return path_ + "/checkpoints"; }

 private:
  std::string path_;
};

// Appends one JSON object per line; every line is flushed so a kill loses at most one.
class MetricsWriter {
 public:
  MetricsWriter() = default;
  static Result<MetricsWriter> Open(const std::string& path);
  // Adds "t" (unix seconds) in front of the fields.
  void Write(const JsonObject& fields);
  void Flush();

 private:
  struct Closer { void operator()(std::FILE* f) const { if (f) std::fclose(f); } };
  std::unique_ptr<std::FILE, Closer> file_;
};

// Sets up a process: opens the run directory, the log (stderr + file) and the metrics file,
// installs SIGINT/SIGTERM handling and writes the effective config once.
struct ProcessContext {
  RunDir run_dir;
  MetricsWriter metrics;
  std::string process_name;
};
Result<ProcessContext> StartProcess(const Config& cfg, const std::string& process_name);

double WallSeconds();   // unix time
double MonotonicSeconds();

}  // namespace ssc
