#include "deploy/plot/metrics_file.h"

#include <gtest/gtest.h>

namespace ssc::plot {
namespace {

TEST(KeepNewestRun, DropsEarlierRunsOfAnAppendedFile) {
  std::vector<Record> r = {{{"frames", 10}}, {{"frames", 20}}, {{"other", 1}}, {{"frames", 5}}, {{"frames", 15}}};
  KeepNewestRun(r, "frames");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].at("frames"), 5);
  EXPECT_EQ(r[1].at("frames"), 15);
}

TEST(KeepNewestRun, KeepsAResumedRunWhoseCountersContinue) {
  std::vector<Record> r = {{{"frames", 10}}, {{"frames", 20}}, {{"frames", 20}}, {{"frames", 30}}};
  KeepNewestRun(r, "frames");
  EXPECT_EQ(r.size(), 4u);
}

}  // namespace
}  // namespace ssc::plot
