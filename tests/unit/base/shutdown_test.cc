#include "common/base/shutdown.h"

#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <thread>

namespace ssc {
namespace {

// One test only: shutdown is process-wide and latches.
TEST(Shutdown, SignalSetsFlagWakesSleepersAndRunsCallbacks) {
  Shutdown::Install();
  EXPECT_FALSE(Shutdown::Requested());
  std::atomic<int> called{0};
  Shutdown::OnShutdown([&] { called++; });
  std::atomic<bool> woke{false};
  std::thread sleeper([&] { woke = Shutdown::SleepFor(60.0); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_EQ(raise(SIGTERM), 0);
  sleeper.join();  // returns long before 60 s only if the signal woke it
  EXPECT_TRUE(woke.load());
  EXPECT_TRUE(Shutdown::Requested());
  for (int i = 0; i < 100 && called.load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(called.load(), 1);
  // A callback registered after the fact runs at once.
  int late = 0;
  Shutdown::OnShutdown([&] { late++; });
  EXPECT_EQ(late, 1);
}

}  // namespace
}  // namespace ssc
