#include "common/rl/stats.h"

#include <gtest/gtest.h>

namespace ssc::rl {
namespace {

TEST(StatsTest, MinMeanMax) {
  MinMeanMax m;
  EXPECT_EQ(m.count(), 0);
  EXPECT_EQ(m.mean(), 0.0);
  m.Add(3);
  m.Add(-1);
  m.Add(4);
  EXPECT_EQ(m.min(), -1);
  EXPECT_EQ(m.max(), 4);
  EXPECT_DOUBLE_EQ(m.mean(), 2.0);
  EXPECT_EQ(m.Json().Str(), R"({"min":-1,"mean":2,"max":4})");
  m.Reset();
  EXPECT_EQ(m.count(), 0);
}

TEST(StatsTest, RateMeter) {
  RateMeter r(10.0);
  EXPECT_DOUBLE_EQ(r.Take(100, 12.0), 50.0);
  EXPECT_DOUBLE_EQ(r.Take(130, 13.0), 30.0);
  EXPECT_DOUBLE_EQ(r.Take(130, 13.0), 0.0);
}

TEST(StatsTest, EpisodeTally) {
  EpisodeTally t;
  t.Add("oracle", 1.0, true);
  t.Add("oracle", 0.0, false);
  t.Add("eval", 1.0, true);
  EXPECT_DOUBLE_EQ(t.success_rate("oracle"), 0.5);
  EXPECT_DOUBLE_EQ(t.success_rate("eval"), 1.0);
  EXPECT_DOUBLE_EQ(t.success_rate("random"), -1.0);
  EXPECT_EQ(t.episodes("oracle"), 2);
  EXPECT_EQ(t.Json().Str(),
            R"({"eval":{"episodes":1,"success":1,"return":1},"oracle":{"episodes":2,"success":0.5,"return":0.5}})");
}

}  // namespace
}  // namespace ssc::rl
