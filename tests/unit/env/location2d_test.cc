#include "env/location2d/location2d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "env/experts.h"

namespace ssc::env {
namespace {

std::unique_ptr<Location2dEnv> MakeLocation(const std::map<std::string, std::string>& params = {}) {
  auto env = MakeEnv("location2d", params);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::unique_ptr<Location2dEnv>(static_cast<Location2dEnv*>(std::move(env).value().release()));
}

TEST(Location2dTest, TheRoomIsAnLInTheBottomLeft) {
  auto env = MakeLocation();
  EXPECT_EQ(env->room_cells().size(), 75u);  // 10x10 minus the 5x5 upper-right quadrant
  EXPECT_TRUE(env->InRoom(0, 0));
  EXPECT_TRUE(env->InRoom(9, 4));
  EXPECT_TRUE(env->InRoom(4, 9));
  EXPECT_FALSE(env->InRoom(5, 5));
  EXPECT_FALSE(env->InRoom(10, 0));
  EXPECT_FALSE(env->InRoom(0, 10));
  EXPECT_FALSE(env->InRoom(-1, 0));
  EXPECT_EQ(env->spec().height, 32);
  EXPECT_EQ(env->spec().goal.high[1], 16.0f);
}

TEST(Location2dTest, RenderShowsRoomAndAgentWithYUp) {
  auto env = MakeLocation();
  std::vector<uint8_t> obs(env->spec().obs_size());
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env->Reset(seed);
    env->Observe(obs);
    for (int row = 0; row < 32; ++row)
      for (int col = 0; col < 32; ++col) {
        const int x = col / 2, y = 15 - row / 2;
        const uint8_t v = obs[(row * 32 + col) * 3];
        const uint8_t expect = (x == env->agent_x() && y == env->agent_y()) ? 255 : env->InRoom(x, y) ? 128 : 16;
        ASSERT_EQ(v, expect) << "row " << row << " col " << col;
      }
  }
}

TEST(Location2dTest, WallsBlockAndAchievedIsTheCellCentre) {
  auto env = MakeLocation({{"max_steps", "500"}});
  Rng rng(3);
  std::vector<float> achieved(2);
  std::vector<uint8_t> obs(env->spec().obs_size());
  env->Reset(1);
  env->SetGoal(std::vector<float>{15.5f, 15.5f});  // outside the room: never reached
  int moves = 0;
  while (!env->episode_done()) {
    const int x = env->agent_x(), y = env->agent_y();
    env->Step(static_cast<int>(rng.UniformInt(4)));
    ASSERT_TRUE(env->InRoom(env->agent_x(), env->agent_y()));
    ASSERT_LE(std::abs(env->agent_x() - x) + std::abs(env->agent_y() - y), 1);
    moves += (env->agent_x() != x || env->agent_y() != y);
    ASSERT_TRUE(env->AchievedGoal(achieved));
    EXPECT_EQ(achieved[0], env->agent_x() + 0.5f);
    EXPECT_EQ(achieved[1], env->agent_y() + 0.5f);
    // Exactly one white cell.
    env->Observe(obs);
    int white = 0;
    for (size_t i = 0; i < obs.size(); i += 3) white += obs[i] == 255;
    ASSERT_EQ(white, 4);
  }
  EXPECT_FALSE(env->success());
  EXPECT_GT(moves, 100);
}

TEST(Location2dTest, GoalMatchesTheCellHoldingThePoint) {
  auto env = MakeLocation();
  const std::vector<float> a = {3.5f, 2.5f};
  EXPECT_TRUE(env->GoalMatches(a, std::vector<float>{3.0f, 2.99f}));
  EXPECT_FALSE(env->GoalMatches(a, std::vector<float>{4.0f, 2.5f}));
  EXPECT_FALSE(env->GoalMatches(a, std::vector<float>{3.5f, 1.99f}));
}

TEST(Location2dTest, GoalDistributions) {
  auto env = MakeLocation();
  env->Reset(0);
  Rng rng(5);
  std::vector<float> g(2);
  int upper_arm = 0;
  for (int i = 0; i < 2000; ++i) {
    ASSERT_TRUE(env->SampleValidGoal(rng, g));
    EXPECT_TRUE(env->InRoom(static_cast<int>(g[0]), static_cast<int>(g[1])));
    env->SampleEvalGoal(rng, g);
    EXPECT_TRUE(env->InRoom(static_cast<int>(g[0]), static_cast<int>(g[1])));
    upper_arm += g[1] >= 5.0f;
    env->SampleDesiredGoal(rng, g);
    EXPECT_TRUE(env->InRoom(static_cast<int>(g[0]), static_cast<int>(g[1])));
    EXPECT_GE(g[1], 5.0f);
  }
  // Eval is uniform over 75 cells, 25 of which are in the upper arm: ~1/3.
  EXPECT_NEAR(upper_arm / 2000.0, 1.0 / 3.0, 0.05);
}

// The BFS expert reaches every room cell (its centre and a corner point) from random starts.
TEST(Location2dTest, ExpertReachesAllRoomCells) {
  auto env = MakeLocation();
  uint64_t seed = 0;
  for (const auto& [x, y] : env->room_cells()) {
    for (const float off : {0.5f, 0.01f, 0.99f}) {
      env->Reset(seed++);
      env->SetGoal(std::vector<float>{x + off, y + off});
      while (!env->episode_done()) {
        auto a = ExpertAction(*env);
        ASSERT_TRUE(a.ok()) << a.status().message();
        env->Step(*a);
      }
      EXPECT_TRUE(env->success()) << x << "," << y;
    }
  }
}

TEST(Location2dTest, ExpertRejectsGoalsOutsideTheRoom) {
  auto env = MakeLocation();
  env->Reset(0);
  env->SetGoal(std::vector<float>{12.0f, 12.0f});
  EXPECT_FALSE(ExpertAction(*env).ok());
}

}  // namespace
}  // namespace ssc::env
