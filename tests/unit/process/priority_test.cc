#include "common/process/priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include <gtest/gtest.h>

namespace ssc::process {
namespace {

int NiceOf(pid_t tid) { return getpriority(PRIO_PROCESS, static_cast<id_t>(tid)); }
pid_t ThisThread() { return static_cast<pid_t>(syscall(SYS_gettid)); }

// The actor's case: threads that exist when it is called (the DDS node's, in a process that
// started them first) and threads started afterwards all run at least that nice.
TEST(PriorityTest, EveryThreadNowAndLaterRunsAtLeastThatNice) {
  std::atomic<pid_t> early_tid{0};
  std::atomic<bool> release{false};
  std::thread early([&] {
    early_tid = ThisThread();
    while (!release) std::this_thread::yield();
  });
  while (early_tid == 0) std::this_thread::yield();
  const int before = NiceOf(ThisThread());
  ASSERT_LT(before, 7) << "the test process already runs at nice " << before;

  Result<int> nice = NiceAtLeast(7);
  ASSERT_TRUE(nice.ok()) << nice.status().message();
  EXPECT_EQ(*nice, 7);
  EXPECT_EQ(NiceOf(ThisThread()), 7);
  EXPECT_EQ(NiceOf(early_tid), 7);
  int late_nice = -100;
  std::thread late([&] { late_nice = NiceOf(ThisThread()); });
  late.join();
  EXPECT_EQ(late_nice, 7);
  release = true;
  early.join();

  // A lower value lowers nothing (that would need privileges) and says what is in force.
  Result<int> again = NiceAtLeast(3);
  ASSERT_TRUE(again.ok()) << again.status().message();
  EXPECT_EQ(*again, 7);
  EXPECT_EQ(NiceOf(ThisThread()), 7);
}

TEST(PriorityTest, ValuesOutsideTheNiceRangeAreRefused) {
  for (int bad : {-1, 20}) {
    Result<int> r = NiceAtLeast(bad);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), StatusCode::kInvalidArgument);
    EXPECT_NE(r.status().message().find("outside [0, 19]"), std::string::npos) << r.status().message();
  }
}

}  // namespace
}  // namespace ssc::process
