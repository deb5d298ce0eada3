#include "common/process/priority.h"

#include <sys/resource.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>

namespace ssc::process {

Result<int> NiceAtLeast(int nice) {
  if (nice < 0 || nice > 19) return InvalidArgument("nice value " + std::to_string(nice) + " outside [0, 19]");
  std::error_code ec;
  std::filesystem::directory_iterator tasks("/proc/self/task", ec);
  if (ec) return Internal("cannot list /proc/self/task to set the nice value: " + ec.message());
  int in_force = nice;
  for (const auto& entry : tasks) {
    const std::string name = entry.path().filename().string();
    const id_t tid = static_cast<id_t>(std::stoul(name));
    errno = 0;
    const int current = getpriority(PRIO_PROCESS, tid);
    if (current == -1 && errno != 0) {
      if (errno == ESRCH) continue;  // the thread ended meanwhile
      return Internal("getpriority of thread " + name + ": " + std::strerror(errno));
    }
    if (current >= nice) {
      in_force = std::max(in_force, current);
      continue;
    }
    if (setpriority(PRIO_PROCESS, tid, nice) != 0 && errno != ESRCH) {
      return Internal("setpriority(" + std::to_string(nice) + ") of thread " + name + ": " + std::strerror(errno));
    }
  }
  return in_force;
}

}  // namespace ssc::process
