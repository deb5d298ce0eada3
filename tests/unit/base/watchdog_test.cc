#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "common/base/shutdown.h"

namespace ssc {
namespace {

TEST(TeardownWatchdog, QuickScopeEndsNormally) {
  { TeardownWatchdog w(5.0, 3, "quick scope"); }
  SUCCEED();
}

TEST(TeardownWatchdogDeathTest, StuckScopeExitsWithTheGivenCode) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        TeardownWatchdog w(0.2, 3, "stuck scope");
        std::this_thread::sleep_for(std::chrono::seconds(30));
      },
      ::testing::ExitedWithCode(3), "stuck scope still running");
}

}  // namespace
}  // namespace ssc
