// The Goal GAN goal source's actor side without DDS (actor/goal_gan_goal_source.h, paper
// appendix D): the goal memory's size and insertion probability, the 1/3 drawn from it, and
// each goal's repeated attempts under one id.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "actor/goal_gan_goal_source.h"
#include "common/base/rng.h"

namespace ssc::actor {
namespace {

// A generator that writes consecutive goals (k, -k): every goal is distinguishable.
struct CountingGenerator {
  float k = 0.f;
  void operator()(std::span<float> out) {
    k += 1.f;
    out[0] = k;
    out[1] = -k;
  }
};

TEST(GoalMemoryTest, KeepsAtMostItsCapacityReplacingUniformly) {
  GoalMemory memory(/*capacity=*/100, /*goal_dim=*/2);
  Rng rng(1);
  for (int i = 0; i < 1000; ++i) memory.Add(std::vector<float>{float(i), 0.f}, rng);
  EXPECT_EQ(memory.size(), 100);
  EXPECT_EQ(memory.added(), 1000);
  // A uniformly replaced slot: goal i (>= 100) survives the later insertions with probability
  // 0.99^(999 - i), so about 63 of the kept goals are older than the newest 100 (a FIFO: 0).
  std::set<int> seen;
  std::vector<float> g(2);
  for (int i = 0; i < 5000; ++i) {
    memory.Sample(rng, g);
    seen.insert(static_cast<int>(g[0]));
  }
  EXPECT_LE(seen.size(), 100u);
  EXPECT_GT(seen.size(), 90u);  // all 100 kept goals are drawn (5000 draws)
  const auto older = std::count_if(seen.begin(), seen.end(), [](int i) { return i < 900; });
  EXPECT_GT(older, 30);
  EXPECT_LT(older, 90);
}

// Runs `goals` goals of `attempts` attempts each, every attempt ending right after it started.
void RunGoals(GoalGanSchedule& schedule, int goals, int attempts, CountingGenerator& gen) {
  std::vector<float> g(2);
  for (int i = 0; i < goals * attempts; ++i) {
    const uint64_t id = schedule.Next(g, [&](std::span<float> out) { gen(out); });
    schedule.OnAttemptEnd(id, g);
  }
}

TEST(GoalGanScheduleTest, AGeneratedGoalEntersTheMemoryWithItsProbabilityOnce) {
  // 30,000 generated goals (no draws from the memory), 3 attempts each, insertion p = 0.01:
  // Binomial(30000, 0.01), mean 300, sd 17.2. Counting each attempt would give ~900.
  GoalGanSourceOptions o{.memory_size = 10000, .memory_insert_probability = 0.01, .memory_fraction = 0.0};
  GoalGanSchedule schedule(o, /*attempts=*/3, /*goal_dim=*/2, /*seed=*/7);
  CountingGenerator gen;
  RunGoals(schedule, 30000, 3, gen);
  EXPECT_EQ(schedule.generated(), 30000);
  EXPECT_EQ(schedule.from_memory(), 0);
  const int64_t added = schedule.memory().added();
  std::printf("memory insertions: %lld of 30000 goals (expected 300 +- 17)\n", static_cast<long long>(added));
  EXPECT_GT(added, 300 - 5 * 17);
  EXPECT_LT(added, 300 + 5 * 17);
  EXPECT_EQ(schedule.memory().size(), added);  // below the capacity: every insertion kept
}

TEST(GoalGanScheduleTest, TheMemoryStaysAtItsSize) {
  GoalGanSourceOptions o{.memory_size = 50, .memory_insert_probability = 0.5, .memory_fraction = 0.0};
  GoalGanSchedule schedule(o, /*attempts=*/2, /*goal_dim=*/2, /*seed=*/8);
  CountingGenerator gen;
  RunGoals(schedule, 2000, 2, gen);
  EXPECT_EQ(schedule.memory().size(), 50);
  EXPECT_GT(schedule.memory().added(), 900);  // ~1000 insertions into 50 slots
}

TEST(GoalGanScheduleTest, OneThirdFromTheMemoryEachAttemptedNTimesUnderOneId) {
  // Every generated goal enters the memory (p = 1), so it holds goals from the first one on.
  GoalGanSourceOptions o{.memory_size = 10000, .memory_insert_probability = 1.0};
  EXPECT_DOUBLE_EQ(o.memory_fraction, 1.0 / 3.0);  // the default: appendix D's 1/3
  const int attempts = 3, goals = 9000;
  GoalGanSchedule schedule(o, attempts, /*goal_dim=*/2, /*seed=*/9);
  CountingGenerator gen;
  std::vector<float> g(2), first(2);
  uint64_t last_id = 0;
  for (int i = 0; i < goals; ++i) {
    for (int a = 0; a < attempts; ++a) {
      const uint64_t id = schedule.Next(g, [&](std::span<float> out) { gen(out); });
      if (a == 0) {
        EXPECT_EQ(id, last_id + 1);  // a new goal, the next id
        first = g;
      } else {
        EXPECT_EQ(id, last_id);  // the same goal again
        EXPECT_EQ(g, first);
      }
      last_id = id;
      schedule.OnAttemptEnd(id, g);
    }
  }
  EXPECT_EQ(schedule.generated() + schedule.from_memory(), goals);
  // The first goal is generated (the memory is empty); then Binomial(8999, 1/3): sd 44.7.
  const double expected = (goals - 1) / 3.0;
  EXPECT_NEAR(static_cast<double>(schedule.from_memory()), expected, 5 * 44.7);
  EXPECT_EQ(schedule.memory().size(), schedule.generated());
}

}  // namespace
}  // namespace ssc::actor
