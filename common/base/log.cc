#include "common/base/log.h"

#include <chrono>
#include <cstdio>
#include <ctime>
#include <mutex>

namespace ssc::log {
namespace {

struct LogState {
  std::mutex mu;
  std::FILE* file = nullptr;
  std::string process = "proc";
  Level min_level = Level::kInfo;
  std::optional<Problem> last_problem;
};

LogState& State() {
  static LogState s;
  return s;
}

const char* LevelTag(Level l) {
  switch (l) {
    case Level::kDebug: return "D";
    case Level::kInfo: return "I";
    case Level::kWarning: return "W";
    case Level::kError: return "E";
  }
  return "?";
}

}  // namespace

Status Init(const std::string& path, std::string_view process_name) {
  LogState& s = State();
  std::lock_guard<std::mutex> lock(s.mu);
  s.process = std::string(process_name);
  if (path.empty()) return Status::Ok();
  std::FILE* f = std::fopen(path.c_str(), "a");
  if (f == nullptr) return Unavailable("cannot open log file '" + path + "'");
  if (s.file != nullptr) std::fclose(s.file);
  s.file = f;
  return Status::Ok();
}

void SetMinLevel(Level level) { State().min_level = level; }

void Write(Level level, std::string_view message) {
  LogState& s = State();
  if (level < s.min_level) return;
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const int ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%H:%M:%S", &tm);
  std::lock_guard<std::mutex> lock(s.mu);
  if (level >= Level::kWarning) {
    // Bounded: a heartbeat carries it every second.
    constexpr size_t kMaxProblem = 300;
    s.last_problem = Problem{std::chrono::duration<double>(now.time_since_epoch()).count(),
                             std::string(message.substr(0, kMaxProblem))};
  }
  std::fprintf(stderr, "%s.%03d %s %s] %.*s\n", stamp, ms, LevelTag(level), s.process.c_str(),
               static_cast<int>(message.size()), message.data());
  if (s.file != nullptr) {
    std::fprintf(s.file, "%s.%03d %s %s] %.*s\n", stamp, ms, LevelTag(level), s.process.c_str(),
                 static_cast<int>(message.size()), message.data());
    std::fflush(s.file);
  }
}

std::optional<Problem> LastProblem() {
  LogState& s = State();
  std::lock_guard<std::mutex> lock(s.mu);
  return s.last_problem;
}

void Flush() {
  LogState& s = State();
  std::lock_guard<std::mutex> lock(s.mu);
  std::fflush(stderr);
  if (s.file != nullptr) std::fflush(s.file);
}

}  // namespace ssc::log
