#include "common/base/run_dir.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "common/base/log.h"
#include "common/base/shutdown.h"

namespace ssc {

double WallSeconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}
double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Result<RunDir> RunDir::Open(const Config& cfg) {
  const std::string& name = cfg.Str("experiment.name");
  if (name.empty() || name.find_first_of("/\\ \t") != std::string::npos) {
    return InvalidArgument("experiment.name '" + name + "' must be non-empty without '/' or spaces");
  }
  RunDir d;
  d.path_ = cfg.Str("experiment.run_root") + "/" + name;
  std::error_code ec;
  std::filesystem::create_directories(d.CheckpointDir(), ec);
  if (ec) return Unavailable("cannot create run directory '" + d.path_ + "': " + ec.message());
  return d;
}

namespace {

// A process killed mid-write leaves a last line without its newline; a restarted process
// (--resume) appending after it would glue its first record to that fragment. The fragment is
// cut off first (a kill loses at most that one record).
Status DropPartialLastLine(const std::string& path) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size == 0) return Status::Ok();  // no file yet, or empty
  std::ifstream in(path, std::ios::binary);
  std::string tail;
  const std::streamoff want = static_cast<std::streamoff>(std::min<std::uintmax_t>(size, 1 << 20));
  in.seekg(-want, std::ios::end);
  tail.resize(static_cast<size_t>(want));
  in.read(tail.data(), want);
  if (!in || tail.back() == '\n') return Status::Ok();
  const size_t nl = tail.rfind('\n');
  const std::uintmax_t keep = nl == std::string::npos ? size - static_cast<std::uintmax_t>(want) : size - (tail.size() - nl - 1);
  std::filesystem::resize_file(path, keep, ec);
  if (ec) return Unavailable("cannot cut the partial last line of '" + path + "': " + ec.message());
  log::Warn("metrics file '{}' ended in a partial line (a killed process); cut it off", path);
  return Status::Ok();
}

}  // namespace

Result<MetricsWriter> MetricsWriter::Open(const std::string& path) {
  SSC_RETURN_IF_ERROR(DropPartialLastLine(path));
  MetricsWriter w;
  w.file_.reset(std::fopen(path.c_str(), "a"));
  if (!w.file_) return Unavailable("cannot open metrics file '" + path + "'");
  return w;
}

void MetricsWriter::Write(const JsonObject& fields) {
  if (!file_) return;
  char stamp[48];
  std::snprintf(stamp, sizeof stamp, "{\"t\":%.3f}", WallSeconds());  // millisecond resolution
  std::string s = stamp;
  if (!fields.empty()) {
    s.back() = ',';  // appended, not "," + ...: operator+ trips a GCC 12 -Wrestrict false positive
    s.append(fields.Str(), 1);
  }
  std::fputs(s.c_str(), file_.get());
  std::fputc('\n', file_.get());
  std::fflush(file_.get());
}

void MetricsWriter::Flush() {
  if (file_) std::fflush(file_.get());
}

Result<ProcessContext> StartProcess(const Config& cfg, const std::string& process_name) {
  Shutdown::Install();
  ProcessContext ctx;
  SSC_ASSIGN_OR_RETURN(ctx.run_dir, RunDir::Open(cfg));
  ctx.process_name = process_name;
  SSC_RETURN_IF_ERROR(log::Init(ctx.run_dir.LogPath(process_name), process_name));
  SSC_ASSIGN_OR_RETURN(ctx.metrics, MetricsWriter::Open(ctx.run_dir.MetricsPath(process_name)));
  std::ofstream(ctx.run_dir.path() + "/config." + process_name + ".txt") << cfg.Dump();
  return ctx;
}

}  // namespace ssc
