#include "common/base/shutdown.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>

#include "common/base/log.h"

namespace ssc {
namespace {

std::atomic<bool> g_requested{false};
int g_pipe[2] = {-1, -1};

struct Callbacks {
  std::mutex mu;
  std::condition_variable cv;
  std::map<int, std::function<void()>> fns;
  int next_id = 1;
  bool fired = false;
};

Callbacks& Cbs() {
  static Callbacks c;
  return c;
}

extern "C" void HandleSignal(int) {
  g_requested.store(true);
  const char b = 1;
  if (g_pipe[1] >= 0) {
    ssize_t r = write(g_pipe[1], &b, 1);
    (void)r;
  }
}

void Fire() {
  Callbacks& c = Cbs();
  std::map<int, std::function<void()>> fns;
  {
    std::lock_guard<std::mutex> lock(c.mu);
    if (c.fired) return;
    c.fired = true;
    fns = c.fns;
  }
  c.cv.notify_all();
  for (auto& [id, fn] : fns) fn();
}

void Watch() {
  char b;
  while (true) {
    ssize_t r = read(g_pipe[0], &b, 1);
    if (r == 1 || (r < 0 && errno != EINTR)) break;
  }
  Fire();
}

}  // namespace

void Shutdown::Install() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (pipe(g_pipe) != 0) return;
    fcntl(g_pipe[1], F_SETFL, O_NONBLOCK);
    struct sigaction sa {};
    sa.sa_handler = HandleSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::thread(Watch).detach();
  });
}

bool Shutdown::Requested() { return g_requested.load(); }

void Shutdown::Request() {
  g_requested.store(true);
  if (g_pipe[1] >= 0) {
    HandleSignal(0);
  } else {
    Fire();
  }
}

int Shutdown::OnShutdown(std::function<void()> callback) {
  Callbacks& c = Cbs();
  bool run_now = false;
  int id;
  {
    std::lock_guard<std::mutex> lock(c.mu);
    id = c.next_id++;
    c.fns.emplace(id, callback);
    run_now = c.fired;
  }
  if (run_now) callback();
  return id;
}

void Shutdown::Remove(int id) {
  Callbacks& c = Cbs();
  std::lock_guard<std::mutex> lock(c.mu);
  c.fns.erase(id);
}

bool Shutdown::SleepFor(double seconds) {
  Callbacks& c = Cbs();
  std::unique_lock<std::mutex> lock(c.mu);
  return c.cv.wait_for(lock, std::chrono::duration<double>(seconds), [] { return g_requested.load(); });
}

struct TeardownWatchdog::State {
  std::mutex mu;
  std::condition_variable cv;
  bool done = false;
  std::thread thread;
};

TeardownWatchdog::TeardownWatchdog(double seconds, int exit_code, const char* what) : state_(new State) {
  State* st = state_;
  st->thread = std::thread([st, seconds, exit_code, what] {
    std::unique_lock<std::mutex> lock(st->mu);
    if (st->cv.wait_for(lock, std::chrono::duration<double>(seconds), [st] { return st->done; })) return;
    log::Error("{} still running after {:.0f} s; exiting (state was saved before it started)", what, seconds);
    log::Flush();
    std::fflush(nullptr);
    std::_Exit(exit_code);
  });
}

TeardownWatchdog::~TeardownWatchdog() {
  {
    std::lock_guard<std::mutex> lock(state_->mu);
    state_->done = true;
  }
  state_->cv.notify_all();
  state_->thread.join();
  delete state_;
}

}  // namespace ssc
