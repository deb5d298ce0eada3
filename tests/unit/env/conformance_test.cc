// Conformance suite: every registered env, with default params, must satisfy these.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <optional>
#include <vector>

#include "common/base/config.h"
#include "env/env.h"
#include "env/env_spec.h"
#include "env/experts.h"

namespace ssc::env {
namespace {

std::unique_ptr<Env> Make(const std::string& name) {
  auto env = MakeEnv(name, {});
  EXPECT_TRUE(env.ok()) << env.status().message();
  return std::move(env).value();
}

void ExpectInBounds(const EnvSpec& spec, std::span<const float> g) {
  for (int i = 0; i < spec.goal.dim; ++i) {
    EXPECT_GE(g[i], spec.goal.low[i]);
    EXPECT_LE(g[i], spec.goal.high[i]);
  }
}

std::string Describe(const EnvSpec& s) {
  std::ostringstream os;
  os << s.name << " " << s.height << "x" << s.width << "x" << s.channels << " actions " << s.num_actions
     << " max_steps " << s.max_steps << " goal dim " << s.goal.dim << " [";
  for (int i = 0; i < static_cast<int>(s.goal.low.size()); ++i) os << " " << s.goal.low[i];
  os << " ] [";
  for (int i = 0; i < static_cast<int>(s.goal.high.size()); ++i) os << " " << s.goal.high[i];
  os << " ]";
  return os.str();
}

// This binary links ssc::env, so every registered env must be makeable here: the weak reference
// to its factory in its registration bound to the definition in its implementation library (a
// declaration that does not match the definition would leave it null).
TEST(RegistryConformanceTest, EveryRegisteredEnvHasItsImplementation) {
  const std::vector<std::string> specs = RegisteredEnvSpecs(), envs = RegisteredEnvs();
  EXPECT_EQ(specs, envs);
  for (const char* n : {"alchemy", "location2d", "room3d", "trivial"}) {
    EXPECT_NE(std::find(specs.begin(), specs.end(), n), specs.end()) << n;
    const EnvRegistration* reg = FindEnv(n);
    ASSERT_NE(reg, nullptr) << n;
    EXPECT_NE(reg->expert, nullptr) << n;  // each builtin has a scripted expert
  }
}

class ConformanceTest : public ::testing::TestWithParam<std::string> {};

// Values near a param's default that the env may accept: default +- 1 and doubled for an
// integer, doubled and halved for a number.
std::vector<std::string> NearbyValues(const std::string& default_value) {
  if (auto i = ParseInt(default_value); i.ok()) {
    return {std::to_string(*i + 1), std::to_string(*i - 1), std::to_string(*i * 2)};
  }
  if (auto f = ParseFloat(default_value); f.ok()) {
    std::ostringstream twice, half;
    twice << *f * 2;
    half << *f / 2;
    return {twice.str(), half.str()};
  }
  return {};
}

// SpecOf(name, params) is what MakeEnv(name, params)->spec() is, without constructing the env:
// with the defaults and with each param moved off its default; where MakeEnv refuses a value,
// SpecOf refuses it with the same error.
TEST_P(ConformanceTest, SpecOfMatchesTheInstanceSpec) {
  const EnvRegistration* reg = FindEnv(GetParam());
  ASSERT_NE(reg, nullptr);
  std::vector<std::map<std::string, std::string>> cases = {{}};
  for (const ParamSpec& p : reg->params)
    for (const std::string& v : NearbyValues(p.default_value)) cases.push_back({{p.name, v}});
  int non_default_ok = 0;
  for (const auto& params : cases) {
    std::string label;
    for (const auto& [k, v] : params) label += k + "=" + v;
    auto env = MakeEnv(GetParam(), params);
    auto spec = SpecOf(GetParam(), params);
    ASSERT_EQ(env.ok(), spec.ok()) << label << ": " << env.status().message() << " / " << spec.status().message();
    if (!env.ok()) {
      EXPECT_EQ(env.status().message(), spec.status().message()) << label;
      continue;
    }
    EXPECT_TRUE((*env)->spec() == *spec) << label << ": instance " << Describe((*env)->spec()) << " vs SpecOf "
                                         << Describe(*spec);
    non_default_ok += !params.empty();
  }
  if (!reg->params.empty()) {
    EXPECT_GT(non_default_ok, 0) << "no non-default param value was accepted";
  }
}

TEST_P(ConformanceTest, SpecShapesMatchObservations) {
  auto env = Make(GetParam());
  const EnvSpec& spec = env->spec();
  EXPECT_EQ(spec.name, GetParam());
  EXPECT_EQ(spec.obs_size(), spec.height * spec.width * spec.channels);
  EXPECT_GT(spec.num_actions, 0);
  EXPECT_GT(spec.max_steps, 0);
  ASSERT_EQ(static_cast<int>(spec.goal.low.size()), spec.goal.dim);
  for (int i = 0; i < spec.goal.dim; ++i) EXPECT_LT(spec.goal.low[i], spec.goal.high[i]);
  env->Reset(3);
  std::vector<uint8_t> obs(spec.obs_size()), first(spec.obs_size());
  env->Observe(obs);
  env->FirstObservation(first);
  EXPECT_EQ(obs, first);
  std::vector<float> achieved(spec.goal.dim);
  if (env->AchievedGoal(achieved)) ExpectInBounds(spec, achieved);
}

// Same seed and actions give the same observations, rewards and achieved goals.
TEST_P(ConformanceTest, DeterministicUnderSeed) {
  auto a = Make(GetParam());
  auto b = Make(GetParam());
  const EnvSpec& spec = a->spec();
  std::vector<uint8_t> oa(spec.obs_size()), ob(spec.obs_size());
  std::vector<float> goal(spec.goal.dim), ga(spec.goal.dim), gb(spec.goal.dim);
  Rng actions(11), goals_a(5), goals_b(5);
  for (uint64_t seed = 100; seed < 120; ++seed) {
    a->Reset(seed);
    b->Reset(seed);
    a->SampleEvalGoal(goals_a, goal);
    a->SetGoal(goal);
    b->SampleEvalGoal(goals_b, ga);
    ASSERT_EQ(goal, ga);
    b->SetGoal(ga);
    while (!a->episode_done()) {
      const int act = static_cast<int>(actions.UniformInt(spec.num_actions));
      const StepResult ra = a->Step(act), rb = b->Step(act);
      ASSERT_EQ(ra.reward, rb.reward);
      ASSERT_EQ(ra.done, rb.done);
      ASSERT_EQ(ra.truncated, rb.truncated);
      a->Observe(oa);
      b->Observe(ob);
      ASSERT_EQ(oa, ob);
      ASSERT_EQ(a->AchievedGoal(ga), b->AchievedGoal(gb));
    }
    EXPECT_TRUE(b->episode_done());
  }
}

// Different seeds give different episodes (new layouts / start positions).
TEST_P(ConformanceTest, SeedsVaryTheEpisode) {
  auto env = Make(GetParam());
  std::vector<uint8_t> first(env->spec().obs_size()), obs(env->spec().obs_size());
  env->Reset(0);
  env->Observe(first);
  int different = 0;
  for (uint64_t seed = 1; seed < 20; ++seed) {
    env->Reset(seed);
    env->Observe(obs);
    different += obs != first;
  }
  EXPECT_GT(different, 5);
}

// 10,000 random steps with resets at done; the base's bookkeeping and the reward rule hold.
TEST_P(ConformanceTest, RandomRolloutInvariants) {
  auto env = Make(GetParam());
  const EnvSpec& spec = env->spec();
  std::vector<uint8_t> obs(spec.obs_size());
  std::vector<float> goal(spec.goal.dim), achieved(spec.goal.dim);
  Rng rng(1234);
  uint64_t seed = 0;
  int episodes = 0, successes = 0;
  env->Reset(seed++);
  auto new_goal = [&] {
    // Alternate the three distributions so each is exercised.
    switch (episodes % 3) {
      case 0: if (!env->SampleValidGoal(rng, goal)) env->SampleEvalGoal(rng, goal); break;
      case 1: env->SampleDesiredGoal(rng, goal); break;
      default: env->SampleEvalGoal(rng, goal); break;
    }
    ExpectInBounds(spec, goal);
    env->SetGoal(goal);
  };
  new_goal();
  for (int i = 0; i < 10000; ++i) {
    const StepResult r = env->Step(static_cast<int>(rng.UniformInt(spec.num_actions)));
    ASSERT_TRUE(r.reward == 0.0f || r.reward == 1.0f);
    env->Observe(obs);
    const bool has_achieved = env->AchievedGoal(achieved);
    if (has_achieved) ExpectInBounds(spec, achieved);
    if (r.reward == 1.0f) {
      ASSERT_TRUE(has_achieved);
      ASSERT_TRUE(env->GoalMatches(achieved, goal));
      ASSERT_TRUE(r.done);
      ASSERT_FALSE(r.truncated);
      ASSERT_TRUE(env->success());
    } else {
      ASSERT_FALSE(has_achieved && env->GoalMatches(achieved, goal));
      ASSERT_EQ(r.done, env->steps() == spec.max_steps);
      ASSERT_EQ(r.truncated, r.done);
    }
    ASSERT_LE(env->steps(), spec.max_steps);
    ASSERT_EQ(env->episode_done(), r.done);
    if (r.done) {
      ++episodes;
      successes += r.reward == 1.0f;
      env->Reset(seed++);
      ASSERT_EQ(env->steps(), 0);
      ASSERT_FALSE(env->has_goal());
      new_goal();
    }
  }
  EXPECT_GT(episodes, 10);
}

TEST_P(ConformanceTest, GoalDistributionsDeterministicUnderSeed) {
  auto env = Make(GetParam());
  const int dim = env->spec().goal.dim;
  auto draw = [&](uint64_t env_seed, uint64_t rng_seed) {
    env->Reset(env_seed);
    Rng rng(rng_seed);
    std::vector<float> all, g(dim);
    for (int i = 0; i < 50; ++i) {
      env->SampleEvalGoal(rng, g);
      ExpectInBounds(env->spec(), g);
      all.insert(all.end(), g.begin(), g.end());
      env->SampleDesiredGoal(rng, g);
      ExpectInBounds(env->spec(), g);
      all.insert(all.end(), g.begin(), g.end());
      if (env->SampleValidGoal(rng, g)) ExpectInBounds(env->spec(), g);
      all.insert(all.end(), g.begin(), g.end());
    }
    return all;
  };
  const auto a = draw(7, 99);
  EXPECT_EQ(a, draw(7, 99));
  EXPECT_NE(a, draw(7, 100));
}

TEST_P(ConformanceTest, ConditioningObservationIs4x4x3InUnitRange) {
  auto env = Make(GetParam());
  const EnvSpec& spec = env->spec();
  env->Reset(42);
  std::vector<float> cond(kConditioningSize, -1.0f), again(kConditioningSize);
  env->ConditioningObservation(cond);
  ASSERT_EQ(cond.size(), 48u);
  for (float v : cond) {
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
  // INTER_AREA preserves the mean colour of each channel (up to rounding).
  std::vector<uint8_t> first(spec.obs_size());
  env->FirstObservation(first);
  if (spec.channels == 3) {
    for (int ch = 0; ch < 3; ++ch) {
      double img = 0, small = 0;
      for (int p = 0; p < spec.height * spec.width; ++p) img += first[p * 3 + ch] / 255.0;
      for (int p = 0; p < 16; ++p) small += cond[p * 3 + ch];
      EXPECT_NEAR(img / (spec.height * spec.width), small / 16, 0.02) << "channel " << ch;
    }
  }
  // It is a function of the first observation only: unchanged by steps.
  std::vector<float> goal(spec.goal.dim);
  Rng rng(1);
  env->SampleEvalGoal(rng, goal);
  env->SetGoal(goal);
  for (int i = 0; i < 5 && !env->episode_done(); ++i) env->Step(static_cast<int>(rng.UniformInt(spec.num_actions)));
  env->ConditioningObservation(again);
  EXPECT_EQ(cond, again);
}

// Where an expert exists, it reaches every sampled oracle goal.
TEST_P(ConformanceTest, ExpertReachesOracleGoals) {
  auto env = Make(GetParam());
  if (!HasExpert(*env)) GTEST_SKIP() << "no expert for " << GetParam();
  std::vector<float> goal(env->spec().goal.dim);
  Rng rng(77);
  for (uint64_t seed = 0; seed < 200; ++seed) {
    env->Reset(seed);
    ASSERT_TRUE(env->SampleValidGoal(rng, goal));
    env->SetGoal(goal);
    while (!env->episode_done()) {
      auto a = ExpertAction(*env);
      ASSERT_TRUE(a.ok()) << a.status().message();
      env->Step(*a);
    }
    EXPECT_TRUE(env->success()) << "seed " << seed;
  }
}

// IsValidGoal is the oracle's support: every oracle goal is valid; where an expert exists, a
// uniform goal the expert reaches was valid and one it cannot reach (FailedPrecondition) was not.
TEST_P(ConformanceTest, IsValidGoalAgreesWithTheOracleAndTheExpert) {
  auto env = Make(GetParam());
  const EnvSpec& spec = env->spec();
  std::vector<float> goal(spec.goal.dim);
  Rng rng(91);
  int valid = 0, invalid = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    env->Reset(seed);
    if (!env->SampleValidGoal(rng, goal)) continue;
    const std::optional<bool> v = env->IsValidGoal(goal);
    if (!v) GTEST_SKIP() << GetParam() << " cannot tell valid goals";
    EXPECT_TRUE(*v) << "oracle goal judged invalid, seed " << seed;
    if (!HasExpert(*env)) continue;
    // A uniform goal: the expert's verdict on it must match IsValidGoal.
    env->Reset(seed);
    for (int d = 0; d < spec.goal.dim; ++d) goal[d] = static_cast<float>(rng.Uniform(spec.goal.low[d], spec.goal.high[d]));
    const bool judged = *env->IsValidGoal(goal);
    env->SetGoal(goal);
    bool reachable = true;
    while (!env->episode_done()) {
      auto a = ExpertAction(*env);
      if (!a.ok()) {
        reachable = false;
        break;
      }
      env->Step(*a);
    }
    reachable = reachable && env->success();
    EXPECT_EQ(judged, reachable) << "seed " << seed;
    (judged ? valid : invalid) += 1;
  }
  if (HasExpert(*env)) {
    EXPECT_GT(valid + invalid, 0);
  }
}

INSTANTIATE_TEST_SUITE_P(AllEnvs, ConformanceTest, ::testing::ValuesIn(RegisteredEnvs()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace ssc::env
