#include "common/nn/parallel.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ssc::nn::internal {
namespace {

// One RunParts call. Workers that wake late still hold it (shared_ptr) and find no part left.
struct Job {
  const std::function<void(int)>* task = nullptr;
  int parts = 0;
  std::atomic<int> next{1};  // part 0 is the caller's
  std::atomic<int> pending{0};
};

// Workers wait for a new job, claim parts with the job's atomic counter and report each
// finished part; the caller claims parts too and then waits for the count to reach zero.
class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  void Run(int parts, const std::function<void(int)>& task) {
    std::lock_guard<std::mutex> run_lock(run_mu_);
    Grow(parts - 1);
    auto job = std::make_shared<Job>();
    job->task = &task;
    job->parts = parts;
    job->pending.store(parts - 1);
    {
      std::lock_guard<std::mutex> lock(mu_);
      current_ = job;
      ++generation_;
    }
    wake_.notify_all();
    task(0);
    Drain(*job);
    // The workers' parts are short: spin briefly before blocking.
    const auto spin_until = std::chrono::steady_clock::now() + std::chrono::microseconds(200);
    while (job->pending.load() > 0 && std::chrono::steady_clock::now() < spin_until) std::this_thread::yield();
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [&] { return job->pending.load() == 0; });
    current_.reset();
  }

 private:
  // Claims and runs parts of `job` until none is left.
  void Drain(Job& job) {
    while (true) {
      const int p = job.next.fetch_add(1);
      if (p >= job.parts) return;
      (*job.task)(p);
      if (job.pending.fetch_sub(1) == 1) {
        std::lock_guard<std::mutex> lock(mu_);
        done_.notify_all();
      }
    }
  }

  void Grow(int n) {
    while (static_cast<int>(workers_.size()) < n) workers_.emplace_back([this] { Loop(); });
  }

  void Loop() {
    uint64_t seen = 0;
    while (true) {
      std::shared_ptr<Job> job;
      {
        std::unique_lock<std::mutex> lock(mu_);
        wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        job = current_;
      }
      if (job) Drain(*job);
    }
  }

  std::mutex run_mu_;  // one job at a time
  std::mutex mu_;
  std::condition_variable wake_, done_;
  std::vector<std::thread> workers_;
  std::shared_ptr<Job> current_;
  uint64_t generation_ = 0;
  bool stop_ = false;
};

Pool& GetPool() {
  static Pool pool;
  return pool;
}

}  // namespace

void RunParts(int parts, const std::function<void(int)>& task) {
  if (parts <= 1) {
    task(0);
    return;
  }
  GetPool().Run(parts, task);
}

}  // namespace ssc::nn::internal
