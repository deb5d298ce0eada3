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

// Bounds the time a process spends tearing down after its work is saved: if the guarded scope
// (e.g. deleting DDS entities, which Cyclone 0.10 can block on while peers keep writing) has
// not ended within `seconds`, logs that, flushes and leaves with `exit_code`. Checkpoints and
// metrics must be complete before the watchdog is armed.
class TeardownWatchdog {
 public:
  TeardownWatchdog(double seconds, int exit_code, const char* what);
  ~TeardownWatchdog();
  TeardownWatchdog(const TeardownWatchdog&) = delete;
  TeardownWatchdog& operator=(const TeardownWatchdog&) = delete;

 private:
  struct State;
  State* state_;
};

}  // namespace ssc
