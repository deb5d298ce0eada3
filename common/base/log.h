// Process log: one line per event, to stderr and to runs/<name>/<process>.log.
#pragma once

#include <fmt/format.h>

#include <optional>
#include <string>
#include <string_view>

#include "common/base/status.h"

namespace ssc::log {

enum class Level { kDebug, kInfo, kWarning, kError };

// Opens `path` for appending (empty: stderr only). Safe to call once at start.
Status Init(const std::string& path, std::string_view process_name);
void SetMinLevel(Level level);
void Write(Level level, std::string_view message);
void Flush();

// The newest warning or error written (its unix time and message): the status heartbeat's
// last_error. Nothing before the first.
struct Problem {
  double unix_s = 0.0;
  std::string message;
};
std::optional<Problem> LastProblem();

template <typename... Args>
void Info(fmt::format_string<Args...> f, Args&&... args) { Write(Level::kInfo, fmt::format(f, std::forward<Args>(args)...)); }
template <typename... Args>
void Warn(fmt::format_string<Args...> f, Args&&... args) { Write(Level::kWarning, fmt::format(f, std::forward<Args>(args)...)); }
template <typename... Args>
void Error(fmt::format_string<Args...> f, Args&&... args) { Write(Level::kError, fmt::format(f, std::forward<Args>(args)...)); }
template <typename... Args>
void Debug(fmt::format_string<Args...> f, Args&&... args) { Write(Level::kDebug, fmt::format(f, std::forward<Args>(args)...)); }

}  // namespace ssc::log
