#include "env/alchemy/alchemy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "env/experts.h"

namespace ssc::env {
namespace {

constexpr int kPx = 22;

std::unique_ptr<AlchemyEnv> MakeAlchemy(const std::map<std::string, std::string>& params = {}) {
  auto env = MakeEnv("alchemy", params);
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::unique_ptr<AlchemyEnv>(static_cast<AlchemyEnv*>(std::move(env).value().release()));
}

uint8_t Byte(float v) { return static_cast<uint8_t>(v * 255.0f + 0.5f); }

const uint8_t* Pixel(const std::vector<uint8_t>& obs, int row, int col) { return &obs[(row * kPx + col) * 3]; }

// An independent full redraw from the env's state, to check the incremental renderer.
std::vector<uint8_t> Reference(const AlchemyEnv& env) {
  std::vector<uint8_t> img(kPx * kPx * 3);
  auto put = [&](int r, int c, int dx, uint8_t R, uint8_t G, uint8_t B) {
    for (int dy = 0; dy < 2; ++dy) {
      uint8_t* p = &img[((2 * r + dy) * kPx + 2 * c + dx) * 3];
      p[0] = R, p[1] = G, p[2] = B;
    }
  };
  for (int r = 0; r < 11; ++r)
    for (int c = 0; c < 11; ++c) {
      const uint8_t v = AlchemyEnv::IsWall(r, c) ? 120 : 40;
      put(r, c, 0, v, v, v);
      put(r, c, 1, v, v, v);
    }
  for (int i = 0; i < env.num_objects(); ++i) {
    if (!env.object_on_floor(i)) continue;
    const auto& o = env.object(i);
    put(env.object_row(i), env.object_col(i), 0, Byte(o[0]), 0, Byte(o[1]));
    put(env.object_row(i), env.object_col(i), 1, Byte(o[2]), 0, Byte(o[3]));
  }
  if (env.carrying()) {
    const auto& o = env.carried();
    put(0, 0, 0, Byte(o[0]), 0, Byte(o[1]));
    put(0, 0, 1, Byte(o[2]), 0, Byte(o[3]));
  }
  put(env.agent_row(), env.agent_col(), 0, 255, 255, 255);
  put(env.agent_row(), env.agent_col(), 1, 255, 255, 255);
  return img;
}

void SetAnyGoal(AlchemyEnv& env) {
  const std::vector<float> unreachable = {0.5f, 0.5f, 0.5f, 0.5f};
  env.SetGoal(unreachable);
}

TEST(AlchemyTest, LayoutObjectsOnDistinctRoomCellsAwayFromTheAgent) {
  auto env = MakeAlchemy();
  for (uint64_t seed = 0; seed < 300; ++seed) {
    env->Reset(seed);
    std::set<std::pair<int, int>> cells;
    for (int i = 0; i < 4; ++i) {
      const int r = env->object_row(i), c = env->object_col(i);
      EXPECT_FALSE(AlchemyEnv::IsWall(r, c));
      EXPECT_FALSE(r == env->agent_row() && c == env->agent_col());
      cells.insert({r, c});
      for (float v : env->object(i)) {
        EXPECT_GE(v, 0.0f);
        EXPECT_LT(v, 1.0f);
      }
    }
    EXPECT_EQ(cells.size(), 4u);
    EXPECT_FALSE(AlchemyEnv::IsWall(env->agent_row(), env->agent_col()));
  }
}

TEST(AlchemyTest, IncrementalRenderMatchesAFullRedraw) {
  auto env = MakeAlchemy({{"max_steps", "300"}});
  std::vector<uint8_t> obs(env->spec().obs_size());
  Rng rng(3);
  int pickups = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    env->Reset(seed);
    SetAnyGoal(*env);
    env->Observe(obs);
    ASSERT_EQ(obs, Reference(*env));
    while (!env->episode_done()) {
      const uint32_t before = env->picked_mask();
      env->Step(static_cast<int>(rng.UniformInt(4)));
      pickups += env->picked_mask() != before;
      env->Observe(obs);
      ASSERT_EQ(obs, Reference(*env)) << "seed " << seed << " step " << env->steps();
    }
  }
  EXPECT_GT(pickups, 20);
}

TEST(AlchemyTest, RenderShowsBothColoursAndTheCarriedObject) {
  auto env = MakeAlchemy();
  env->Reset(5);
  SetAnyGoal(*env);
  std::vector<uint8_t> obs(env->spec().obs_size());
  env->Observe(obs);
  for (int i = 0; i < 4; ++i) {
    const auto& o = env->object(i);
    const int r = env->object_row(i), c = env->object_col(i);
    for (int dy = 0; dy < 2; ++dy) {
      const uint8_t* left = Pixel(obs, 2 * r + dy, 2 * c);
      const uint8_t* right = Pixel(obs, 2 * r + dy, 2 * c + 1);
      EXPECT_EQ(left[0], Byte(o[0]));
      EXPECT_EQ(left[1], 0);
      EXPECT_EQ(left[2], Byte(o[1]));
      EXPECT_EQ(right[0], Byte(o[2]));
      EXPECT_EQ(right[1], 0);
      EXPECT_EQ(right[2], Byte(o[3]));
    }
  }
  // Nothing carried: the corner is wall.
  EXPECT_EQ(Pixel(obs, 0, 0)[1], 120);
  // Pick up object 0 (avoiding the others) and look at the corner.
  while (env->picked_mask() == 0) env->Step(env->CollectFirstAction(1u));
  ASSERT_EQ(env->picked_mask(), 1u);
  env->Observe(obs);
  const auto& o = env->object(0);
  EXPECT_EQ(Pixel(obs, 1, 0)[0], Byte(o[0]));
  EXPECT_EQ(Pixel(obs, 1, 0)[1], 0);
  EXPECT_EQ(Pixel(obs, 1, 1)[2], Byte(o[3]));
  // The object left the floor: its cell now holds the agent.
  EXPECT_EQ(env->agent_row(), env->object_row(0));
  EXPECT_EQ(Pixel(obs, 2 * env->agent_row(), 2 * env->agent_col())[1], 255);
}

TEST(AlchemyTest, CombinationIsComponentWiseMax) {
  auto env = MakeAlchemy({{"max_steps", "200"}});
  int checked = 0;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    env->Reset(seed);
    SetAnyGoal(*env);
    // Collect object 1, then object 2, touching nothing else.
    if (env->CollectSteps(1u << 1) < 0) continue;
    while (env->picked_mask() == 0 && !env->episode_done()) env->Step(env->CollectFirstAction(1u << 1));
    ASSERT_EQ(env->picked_mask(), 1u << 1);
    std::vector<float> achieved(4);
    ASSERT_TRUE(env->AchievedGoal(achieved));
    EXPECT_EQ(std::vector<float>(env->object(1).begin(), env->object(1).end()), achieved);
    if (env->CollectSteps(1u << 2) < 0) continue;
    while (env->picked_mask() == (1u << 1) && !env->episode_done()) env->Step(env->CollectFirstAction(1u << 2));
    ASSERT_EQ(env->picked_mask(), (1u << 1) | (1u << 2));
    ASSERT_TRUE(env->AchievedGoal(achieved));
    for (int k = 0; k < 4; ++k) EXPECT_EQ(achieved[k], std::max(env->object(1)[k], env->object(2)[k]));
    ++checked;
  }
  EXPECT_GT(checked, 40);
}

TEST(AlchemyTest, ObjectsCannotBeDroppedAndAchievedExistsIffSomethingCarried) {
  auto env = MakeAlchemy({{"max_steps", "400"}});
  Rng rng(9);
  std::vector<float> achieved(4), prev(4);
  for (uint64_t seed = 0; seed < 40; ++seed) {
    env->Reset(seed);
    SetAnyGoal(*env);
    EXPECT_FALSE(env->AchievedGoal(achieved));
    bool had = false;
    uint32_t mask = 0;
    while (!env->episode_done()) {
      env->Step(static_cast<int>(rng.UniformInt(4)));
      const bool has = env->AchievedGoal(achieved);
      EXPECT_EQ(has, env->picked_mask() != 0);
      EXPECT_TRUE(has || !had);  // never goes back to carrying nothing
      EXPECT_EQ(env->picked_mask() & mask, mask);  // picked objects never return to the floor
      for (int i = 0; i < 4; ++i)
        if (env->picked_mask() >> i & 1u) {
          EXPECT_FALSE(env->object_on_floor(i));
        }
      if (has && had) {
        for (int k = 0; k < 4; ++k) EXPECT_GE(achieved[k], prev[k]);
      }
      if (has) {
        const auto expect = env->Combine(env->picked_mask());
        EXPECT_EQ(std::vector<float>(expect.begin(), expect.end()), achieved);
      }
      had = has;
      prev = achieved;
      mask = env->picked_mask();
    }
  }
}

TEST(AlchemyTest, SuccessIsMaxAbsWithinEpsilon) {
  auto env = MakeAlchemy({{"epsilon", "0.1"}});
  const std::vector<float> a = {0.5f, 0.5f, 0.5f, 0.5f};
  EXPECT_TRUE(env->GoalMatches(a, std::vector<float>{0.59f, 0.41f, 0.5f, 0.5f}));
  EXPECT_FALSE(env->GoalMatches(a, std::vector<float>{0.5f, 0.5f, 0.5f, 0.62f}));
  EXPECT_FALSE(env->GoalMatches(a, std::vector<float>{NAN, 0.5f, 0.5f, 0.5f}));
}

TEST(AlchemyTest, NoRewardWithoutPickingUp) {
  // The goal equals the colour of no object; the carried-nothing state never scores even if
  // the goal is all zeros.
  auto env = MakeAlchemy();
  Rng rng(1);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env->Reset(seed);
    env->SetGoal(std::vector<float>{0, 0, 0, 0});
    while (!env->episode_done()) {
      const StepResult r = env->Step(static_cast<int>(rng.UniformInt(4)));
      if (r.reward > 0) {
        EXPECT_TRUE(env->carrying());
      }
    }
  }
}

// The scripted expert reaches 1,000 sampled oracle goals, each picking up a subset whose
// combination matches: at the defaults and at the shared alchemy experiment settings
// (deploy/experiments/alchemy/settings.yaml: 2 objects, epsilon 0.25, 30 steps), where the
// oracle goals are the ones the experiments train on.
void ExpectExpertReachesOracleGoals(const std::map<std::string, std::string>& params) {
  auto env = MakeAlchemy(params);
  std::vector<float> goal(4), achieved(4);
  Rng rng(2024);
  std::set<int> sizes;
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    env->Reset(seed);
    ASSERT_TRUE(env->SampleValidGoal(rng, goal));
    env->SetGoal(goal);
    while (!env->episode_done()) {
      auto a = ExpertAction(*env);
      ASSERT_TRUE(a.ok()) << "seed " << seed << ": " << a.status().message();
      env->Step(*a);
    }
    ASSERT_TRUE(env->success()) << "seed " << seed;
    ASSERT_TRUE(env->AchievedGoal(achieved));
    EXPECT_TRUE(env->GoalMatches(achieved, goal));
    sizes.insert(__builtin_popcount(env->picked_mask()));
  }
  EXPECT_EQ(static_cast<int>(sizes.size()), env->num_objects());  // subsets of every size were exercised
}

TEST(AlchemyTest, ExpertReachesOracleGoals) { ExpectExpertReachesOracleGoals({}); }

TEST(AlchemyTest, ExpertReachesOracleGoalsAtTheExperimentSettings) {
  ExpectExpertReachesOracleGoals({{"objects", "2"}, {"epsilon", "0.25"}, {"max_steps", "30"}});
}

bool IsCombinationOfSize(const AlchemyEnv& env, std::span<const float> g, int size) {
  for (uint32_t m = 1; m < 16; ++m) {
    if (size > 0 && __builtin_popcount(m) != size) continue;
    const auto c = env.Combine(m);
    if (std::equal(c.begin(), c.end(), g.begin())) return true;
  }
  return false;
}

TEST(AlchemyTest, DesiredIsHalfTheObjectsAndEvalIsSomeSubset) {
  auto env = MakeAlchemy();
  Rng rng(4);
  std::vector<float> g(4);
  std::vector<int> eval_sizes(5, 0);
  for (uint64_t seed = 0; seed < 200; ++seed) {
    env->Reset(seed);
    env->SampleDesiredGoal(rng, g);
    EXPECT_TRUE(IsCombinationOfSize(*env, g, 2));
    env->SampleEvalGoal(rng, g);
    EXPECT_TRUE(IsCombinationOfSize(*env, g, 0));
    ASSERT_TRUE(env->SampleValidGoal(rng, g));
    EXPECT_TRUE(IsCombinationOfSize(*env, g, 0));
  }
}

TEST(AlchemyTest, ValidGoalRespectsTheStepLimit) {
  // With a step limit of 1 only an object next to the start can be valid.
  auto env = MakeAlchemy({{"max_steps", "1"}});
  Rng rng(8);
  std::vector<float> g(4);
  int valid = 0;
  for (uint64_t seed = 0; seed < 300; ++seed) {
    env->Reset(seed);
    if (!env->SampleValidGoal(rng, g)) continue;
    ++valid;
    env->SetGoal(g);
    auto a = ExpertAction(*env);
    ASSERT_TRUE(a.ok());
    env->Step(*a);
    EXPECT_TRUE(env->success()) << seed;
  }
  EXPECT_GT(valid, 10);
  EXPECT_LT(valid, 300);
}

}  // namespace
}  // namespace ssc::env
