// SIGINT/SIGTERM handling. The handler only sets a flag and writes one byte to a self-pipe; a
// watcher thread then runs the registered wake callbacks (e.g. triggering a DDS guard
// condition), because no dds_* call is allowed inside a signal handler.
#pragma once

#include <functional>

namespace ssc {

class Shutdown {
 public:
  // Installs the handlers and starts the watcher thread (idempotent).
  static void Install();
  static bool Requested();
  // Requests shutdown from code (tests, fatal errors): same path as a signal.
  static void Request();
  // Called once, from the watcher thread, when shutdown is first requested. Returns an id.
  static int OnShutdown(std::function<void()> callback);
  static void Remove(int id);
  // Sleeps up to `seconds`; returns early (true) if shutdown was requested.
  static bool SleepFor(double seconds);
};

}  // namespace ssc
