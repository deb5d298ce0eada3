// Actor building blocks: the unroll buffer's carry-over between unrolls and the goal sources.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "actor/actor.h"
#include "actor/evaluate.h"
#include "actor/goal_source.h"
#include "actor/policy.h"
#include "actor/unroll.h"
#include "common/base/registry.h"
#include "common/models/setter_net.h"
#include "env/env.h"

namespace ssc::actor {
namespace {

// 3-byte frames (1x3x1).
const TrajectoryShape kShape{.unroll_length = 2, .height = 1, .width = 3, .channels = 1,
                             .num_actions = 2, .goal_dim = 1, .state_size = 2};

TEST(UnrollBufferTest, LastObservationStartsTheNextUnroll) {
  UnrollBuffer u(kShape);
  const float logits[2] = {0.1f, 0.2f};
  for (int t = 0; t <= 2; ++t) {
    for (auto& b : u.ObsSlot(t)) b = static_cast<uint8_t>(10 * t);
    u.GoalSlot(t)[0] = static_cast<float>(t);
    u.SetEpisodeStart(t, t == 2);
    if (t < 2) u.RecordStep(t, t == 1 ? 1.f : 0.f, t == 1 ? 0.f : 1.f, /*truncated=*/false, logits);
  }
  ASSERT_TRUE(u.full());
  EXPECT_EQ(u.view().discounts[1], 0.f);
  EXPECT_EQ(u.view().rewards[1], 1.f);
  const float state[2] = {0.5f, -0.5f};
  u.StartNext(state);
  EXPECT_EQ(u.steps(), 0);
  const TrajectoryView v = u.view();
  EXPECT_EQ(v.observations[0], 20);  // observation T is observation 0 of the next unroll
  EXPECT_EQ(v.goals[0], 2.f);
  EXPECT_EQ(v.episode_start[0], 1);
  EXPECT_EQ(v.initial_state[1], -0.5f);
}

// A published unroll's observations go out from the buffer itself (WriteShared): while the
// sample holds it, the next unroll must record elsewhere and leave those bytes alone.
TEST(UnrollBufferTest, NextUnrollNeverWritesTheBufferAPublishedSampleHolds) {
  UnrollBuffer u(kShape);
  const float logits[2] = {0.f, 0.f};
  const float state[2] = {0.f, 0.f};
  auto fill = [&](uint8_t base) {
    for (int t = 0; t <= 2; ++t) {
      for (auto& b : u.ObsSlot(t)) b = static_cast<uint8_t>(base + t);
      if (t < 2) u.RecordStep(0, 0.f, 1.f, /*truncated=*/false, logits);
    }
  };
  fill(10);
  std::shared_ptr<const void> in_flight = u.observations_owner();  // what Cyclone would hold
  const uint8_t* held = u.view().observations.data();
  const std::vector<uint8_t> sent(held, held + u.view().observations.size());
  u.StartNext(state);
  fill(50);
  EXPECT_TRUE(std::equal(sent.begin(), sent.end(), held));  // untouched while in flight
  EXPECT_NE(u.view().observations.data(), held);
  EXPECT_EQ(u.view().observations[0], 50);
  in_flight.reset();  // acknowledged: the buffer is free again
  u.StartNext(state);
  EXPECT_EQ(u.view().observations.data(), held);  // reused, not a third allocation
  EXPECT_EQ(u.view().observations[0], 52);        // observation T of the last unroll
}

// A location2d env reset with seed 3 and the context of its first episode (f = 0.5).
struct Location2dEpisode {
  std::unique_ptr<env::Env> env;
  std::vector<uint8_t> first;
  std::vector<float> cond = std::vector<float>(env::kConditioningSize);
  EpisodeContext Context() {
    env->FirstObservation(first);
    env->ConditioningObservation(cond);
    return EpisodeContext{*env, 0.5f, first, cond};
  }
};
Location2dEpisode MakeLocation2dEpisode() {
  auto env = env::MakeEnv("location2d", {});
  SSC_CHECK_MSG(env.ok(), env.status().message());
  Location2dEpisode ep{std::move(*env), {}};
  ep.env->Reset(3);
  ep.first.resize(static_cast<size_t>(ep.env->spec().obs_size()));
  return ep;
}

TEST(GoalSourceTest, UniformStaysInBoundsAndOracleIsValid) {
  Location2dEpisode ep = MakeLocation2dEpisode();
  env::Env& e = *ep.env;
  std::vector<float> goal(2);
  const EpisodeContext ctx = ep.Context();
  Rng rng(1);
  auto random = MakeGoalSource("uniform", e);
  ASSERT_TRUE(random.ok());
  auto oracle = MakeGoalSource("oracle", e);
  ASSERT_TRUE(oracle.ok());
  EXPECT_EQ((*oracle)->kind(), dds::kGoalOracle);
  EXPECT_EQ((*random)->kind(), dds::kGoalUniform);
  int outside_room = 0;
  for (int i = 0; i < 500; ++i) {
    (*random)->Sample(ctx, rng, goal);
    for (int d = 0; d < 2; ++d) {
      EXPECT_GE(goal[d], e.spec().goal.low[d]);
      EXPECT_LE(goal[d], e.spec().goal.high[d]);
    }
    (*oracle)->Sample(ctx, rng, goal);
    // Oracle goals are cells of the L-shaped room (10x10 minus its upper-right quadrant).
    const int x = static_cast<int>(goal[0]), y = static_cast<int>(goal[1]);
    if (!(x < 10 && y < 10 && !(x >= 5 && y >= 5))) ++outside_room;
  }
  EXPECT_EQ(outside_room, 0);
}

// actor.oracle_invalid_share / _near (ablations): that share of the oracle's goals is replaced
// by goals no expert reaches, within `near` per coordinate of a room goal, or anywhere in the
// invalid part of the box; the rest stay the oracle's. The source reports what it drew.
TEST(GoalSourceTest, OracleInvalidMixDrawsUnreachableGoalsNearTheRoomOrAnywhere) {
  Location2dEpisode ep = MakeLocation2dEpisode();
  env::Env& e = *ep.env;
  std::vector<float> goal(2);
  const EpisodeContext ctx = ep.Context();
  for (const char* near : {"1", "0"}) {
    Config cfg;
    ASSERT_TRUE(cfg.Set("actor.oracle_invalid_share", "0.3").ok());
    ASSERT_TRUE(cfg.Set("actor.oracle_invalid_near", near).ok());
    auto oracle = MakeGoalSource("oracle", e, {&cfg, nullptr});
    ASSERT_TRUE(oracle.ok()) << oracle.status().message();
    Rng rng(5);
    const int n = 4000;
    int invalid = 0, far = 0;
    for (int i = 0; i < n; ++i) {
      (*oracle)->Sample(ctx, rng, goal);
      if (*e.IsValidGoal(goal)) continue;
      ++invalid;
      // More than one cell from every room cell (the room: x, y < 10 without x, y >= 5).
      const float x = goal[0], y = goal[1];
      far += x >= 11.f || y >= 11.f || (x >= 6.f && y >= 6.f);
    }
    EXPECT_NEAR(invalid, 0.3 * n, 0.03 * n) << "near " << near;
    if (std::string(near) == "1") {
      EXPECT_EQ(far, 0);
    } else {
      EXPECT_GT(far, invalid / 2) << far << " of " << invalid;
    }
    JsonObject m;
    (*oracle)->Report(m);
    EXPECT_NE(m.Str().find("\"drawn\":" + std::to_string(invalid)), std::string::npos) << m.Str();
  }
  Config bad;
  EXPECT_FALSE(bad.Set("actor.oracle_invalid_share", "1").ok());  // every goal invalid is no oracle
}

// actor.oracle_uniform_share: that share of the episodes gets a uniform goal over the box (so
// as many invalid goals as the uniform source's rate predicts), the rest the oracle's; the source
// reports how many it drew. 1 would leave no oracle.
TEST(GoalSourceTest, OracleUniformShareMixesInUniformGoals) {
  Location2dEpisode ep = MakeLocation2dEpisode();
  env::Env& e = *ep.env;
  std::vector<float> goal(2);
  const EpisodeContext ctx = ep.Context();
  const int n = 6000;
  auto invalid_share = [&](GoalSource& source, Rng& rng) {
    int invalid = 0;
    for (int i = 0; i < n; ++i) {
      source.Sample(ctx, rng, goal);
      invalid += !*e.IsValidGoal(goal);
    }
    return static_cast<double>(invalid) / n;
  };
  auto uniform = MakeGoalSource("uniform", e);
  ASSERT_TRUE(uniform.ok());
  Rng rng(11);
  const double uniform_invalid = invalid_share(**uniform, rng);
  ASSERT_GT(uniform_invalid, 0.2);  // the L-shaped room leaves a quarter of the box and more
  Config cfg;
  ASSERT_TRUE(cfg.Set("actor.oracle_uniform_share", "0.4").ok());
  auto mixed = MakeGoalSource("oracle", e, {&cfg, nullptr});
  ASSERT_TRUE(mixed.ok()) << mixed.status().message();
  EXPECT_EQ((*mixed)->kind(), dds::kGoalOracle);
  EXPECT_NEAR(invalid_share(**mixed, rng), 0.4 * uniform_invalid, 0.03);
  JsonObject m;
  (*mixed)->Report(m);
  const std::string text = m.Str();
  const size_t at = text.find("\"oracle_uniform\":{\"drawn\":");
  ASSERT_NE(at, std::string::npos) << text;
  const int drawn = std::stoi(text.substr(at + std::string("\"oracle_uniform\":{\"drawn\":").size()));
  EXPECT_NEAR(drawn, 0.4 * n, 0.03 * n);
  // Without the key the oracle reports no mix and draws only room goals.
  Config none;
  auto oracle = MakeGoalSource("oracle", e, {&none, nullptr});
  ASSERT_TRUE(oracle.ok());
  EXPECT_EQ(invalid_share(**oracle, rng), 0.0);
  JsonObject quiet;
  (*oracle)->Report(quiet);
  EXPECT_EQ(quiet.Str().find("oracle_uniform"), std::string::npos) << quiet.Str();
  Config bad;
  EXPECT_FALSE(bad.Set("actor.oracle_uniform_share", "1").ok());
}

TEST(GoalSourceTest, DesiredFollowsTheEnvsDesiredDistribution) {
  auto env = env::MakeEnv("trivial", {});
  ASSERT_TRUE(env.ok());
  (*env)->Reset(1);
  auto s = MakeGoalSource("desired", **env);
  ASSERT_TRUE(s.ok());
  EXPECT_EQ((*s)->kind(), dds::kGoalDesired);
  std::vector<uint8_t> first(static_cast<size_t>((*env)->spec().obs_size()));
  std::vector<float> cond(env::kConditioningSize), goal(1);
  const EpisodeContext ctx{**env, 0.5f, first, cond};
  Rng rng(2);
  (*s)->Sample(ctx, rng, goal);
  EXPECT_EQ(goal[0], (*env)->spec().goal.high[0]);  // the corridor's far end
}

// actor.feasibility_power k: f = u^(1/k) has density k f^(k-1), mean k / (k + 1) and
// P(f < 0.25) = 0.25^k; k = 1 is the paper's U(0,1) draw. Never exactly 0 or 1.
TEST(GoalSourceTest, FeasibilityPowerSkewsTowardHighFAndStaysInside) {
  for (double k : {1.0, 2.0, 3.0}) {
    Rng rng(7);
    const int n = 200000;
    double sum = 0;
    int low = 0;
    for (int i = 0; i < n; ++i) {
      const float f = models::SampleFeasibility(rng, k);
      ASSERT_GT(f, 0.f);
      ASSERT_LT(f, 1.f);
      sum += f;
      low += f < 0.25f;
    }
    EXPECT_NEAR(sum / n, k / (k + 1), 0.005) << "power " << k;
    EXPECT_NEAR(static_cast<double>(low) / n, std::pow(0.25, k), 0.005) << "power " << k;
  }
  Rng a(3), b(3);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(models::SampleFeasibility(a, 2.0), models::SampleFeasibility(b, 2.0));
}

// Every registered name is buildable on a location2d env and builds the source of that name;
// the five sources of actor/ are registered (their registrars survived the static link). The
// schema leaves the names to the registry.
TEST(GoalSourceTest, EveryRegisteredSourceIsBuildable) {
  auto env = env::MakeEnv("location2d", {});
  ASSERT_TRUE(env.ok());
  (*env)->Reset(1);
  const std::vector<std::string> names = RegisteredGoalSources();
  for (const char* n : {"desired", "goal_gan", "oracle", "setter", "uniform"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  for (const std::string& name : names) {
    auto s = MakeGoalSource(name, **env);
    if (name == "setter" || name == "goal_gan") {
      // A learned source needs the actor's DDS runtime (its integration tests run it); without
      // one it is a clear error, not another source.
      ASSERT_FALSE(s.ok());
      EXPECT_EQ(s.status().code(), StatusCode::kFailedPrecondition);
      EXPECT_NE(s.status().message().find("DDS runtime"), std::string::npos) << s.status().message();
      continue;
    }
    ASSERT_TRUE(s.ok()) << name << ": " << s.status().message();
    EXPECT_EQ(dds::GoalSourceName((*s)->kind()), name);
    EXPECT_EQ(FindGoalSource(name)->kind, (*s)->kind());
  }
}

// actor.goal_source: the key lists no choices (every executable links the actor's table, most
// without the goal sources), so the actor's options check the name against the registry before
// the process joins DDS, with an error naming the key and the registered sources.
TEST(ActorOptionsTest, GoalSourceIsCheckedAgainstTheRegistry) {
  const ConfigKey* key = ConfigRegistry::Global().Find("actor.goal_source");
  ASSERT_NE(key, nullptr);
  EXPECT_TRUE(key->constraint.empty()) << key->constraint;
  EXPECT_FALSE(static_cast<bool>(key->choices));
  Config cfg;
  ASSERT_TRUE(cfg.Set("actor.goal_source", "goal_gun").ok());
  Result<ActorOptions> bad = ActorOptions::FromConfig(cfg);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(bad.status().message(), "actor.goal_source: 'goal_gun' is not a registered goal source (registered: " +
                                        JoinNames(RegisteredGoalSources()) + ")");
  for (const std::string& name : RegisteredGoalSources()) {
    ASSERT_TRUE(cfg.Set("actor.goal_source", name).ok());
    Result<ActorOptions> ok = ActorOptions::FromConfig(cfg);
    ASSERT_TRUE(ok.ok()) << name << ": " << ok.status().message();
    EXPECT_EQ(ok->goal_source, name);
  }
}

// Each actor key fills its own member of ActorOptions.
TEST(ActorOptionsTest, EveryKeyFillsItsMember) {
  Config cfg;
  for (const char* kv : {"actor.num_envs=3", "actor.unroll_length=7", "actor.goal_source=uniform",
                         "actor.feasibility_power=2.5", "actor.max_frames=99", "actor.param_wait_report_s=0.5",
                         "actor.eval_envs=2", "actor.threads=4", "actor.credit_retry_s=6",
                         "actor.wait_for_params=false", "actor.wait_for_credits=false"}) {
    const std::string s = kv;
    const size_t eq = s.find('=');
    ASSERT_TRUE(cfg.Set(s.substr(0, eq), s.substr(eq + 1)).ok()) << s;
  }
  Result<ActorOptions> o = ActorOptions::FromConfig(cfg);
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->num_envs, 3);
  EXPECT_EQ(o->unroll_length, 7);
  EXPECT_EQ(o->goal_source, "uniform");
  EXPECT_DOUBLE_EQ(o->feasibility_power, 2.5);
  EXPECT_EQ(o->max_frames, 99);
  EXPECT_DOUBLE_EQ(o->param_wait_report_s, 0.5);
  EXPECT_EQ(o->eval_envs, 2);
  EXPECT_EQ(o->threads, 4);
  EXPECT_DOUBLE_EQ(o->credit_retry_s, 6.0);
  EXPECT_FALSE(o->wait_for_params);
  EXPECT_FALSE(o->wait_for_credits);
}

TEST(GoalSourceTest, UnknownSourceListsTheRegisteredOnes) {
  auto env = env::MakeEnv("trivial", {});
  ASSERT_TRUE(env.ok());
  (*env)->Reset(1);
  auto s = MakeGoalSource("goal_gun", **env);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(s.status().message(),
            "unknown goal source 'goal_gun' (registered: " + JoinNames(RegisteredGoalSources()) + ")");
  EXPECT_NE(s.status().message().find("oracle, setter"), std::string::npos) << s.status().message();
  EXPECT_EQ(FindGoalSource("goal_gun"), nullptr);
}

// The per-episode record solver_eval --per-episode prints: one goal, start and outcome per
// finished episode, consistent with the totals, on the eval distribution (the room), and the
// same episodes for the same seed.
TEST(EvaluateSolverTest, RecordsEveryEpisodesGoalStartAndOutcome) {
  Config cfg;
  ASSERT_TRUE(cfg.Set("env.name", "location2d").ok());
  ASSERT_TRUE(cfg.Set("solver.channels", "4").ok());
  ASSERT_TRUE(cfg.Set("actor.num_envs", "4").ok());
  auto env = env::MakeEnv("location2d", {});
  ASSERT_TRUE(env.ok());
  auto policy = SolverPolicy::Create(cfg, (*env)->spec(), 4, 5);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  auto a = EvaluateSolver(cfg, **policy, 30, 11);
  ASSERT_TRUE(a.ok()) << a.status().message();
  EXPECT_EQ(a->episodes, 30);
  EXPECT_EQ(a->goal_dim, 2);
  ASSERT_EQ(a->goals.size(), 60u);
  ASSERT_EQ(a->starts.size(), 60u);
  ASSERT_EQ(a->succeeded.size(), 30u);
  int64_t successes = 0;
  auto in_room = [](float x, float y) {
    const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
    return cx >= 0 && cy >= 0 && cx < 10 && cy < 10 && !(cx >= 5 && cy >= 5);
  };
  for (int i = 0; i < 30; ++i) {
    successes += a->succeeded[static_cast<size_t>(i)];
    EXPECT_TRUE(in_room(a->goals[2 * i], a->goals[2 * i + 1])) << "episode " << i;
    EXPECT_TRUE(in_room(a->starts[2 * i], a->starts[2 * i + 1])) << "episode " << i;
  }
  EXPECT_EQ(successes, a->successes);
  auto b = EvaluateSolver(cfg, **policy, 30, 11);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->goals, b->goals);
  EXPECT_EQ(a->starts, b->starts);
  EXPECT_EQ(a->succeeded, b->succeeded);
}

TEST(EvaluateSolverTest, DesiredGoalsComeFromTheDesiredDistribution) {
  Config cfg;
  ASSERT_TRUE(cfg.Set("env.name", "location2d").ok());
  ASSERT_TRUE(cfg.Set("solver.channels", "4").ok());
  ASSERT_TRUE(cfg.Set("actor.num_envs", "4").ok());
  auto env = env::MakeEnv("location2d", {});
  ASSERT_TRUE(env.ok());
  auto policy = SolverPolicy::Create(cfg, (*env)->spec(), 4, 5);
  ASSERT_TRUE(policy.ok()) << policy.status().message();
  // location2d's desired goals are the L's upper arm (y >= room / 2 = 5); its eval goals are the
  // whole room, so over 60 episodes some lie below it.
  auto desired = EvaluateSolver(cfg, **policy, 60, 11, EvalGoals::kDesired);
  auto eval = EvaluateSolver(cfg, **policy, 60, 11);
  ASSERT_TRUE(desired.ok() && eval.ok());
  int eval_below = 0;
  for (int i = 0; i < 60; ++i) {
    EXPECT_GE(desired->goals[2 * i + 1], 5.0f) << "episode " << i;
    EXPECT_LT(desired->goals[2 * i], 5.0f) << "episode " << i;
    eval_below += eval->goals[2 * i + 1] < 5.0f ? 1 : 0;
  }
  EXPECT_GT(eval_below, 0);
}

// --goals valid: the oracle's goals (location2d: free cells of the L, which its eval goals are
// not always); --policy random: zero logits, no parameters, the same episodes for the same seed.
TEST(EvaluateSolverTest, ValidGoalsAndTheUniformPolicy) {
  Config cfg;
  ASSERT_TRUE(cfg.Set("env.name", "location2d").ok());
  ASSERT_TRUE(cfg.Set("actor.num_envs", "4").ok());
  auto env = env::MakeEnv("location2d", {});
  ASSERT_TRUE(env.ok());
  auto uniform = UniformPolicy((*env)->spec().num_actions);
  EXPECT_EQ(uniform->num_actions(), (*env)->spec().num_actions);
  EXPECT_EQ(uniform->num_params(), 0u);
  EXPECT_FALSE(uniform->Load(std::vector<float>(3, 1.f), 0).ok());
  auto valid = EvaluateSolver(cfg, *uniform, 60, 11, EvalGoals::kValid);
  auto again = EvaluateSolver(cfg, *uniform, 60, 11, EvalGoals::kValid);
  ASSERT_TRUE(valid.ok() && again.ok()) << valid.status().message();
  EXPECT_EQ(valid->succeeded, again->succeeded);
  EXPECT_EQ(valid->goals, again->goals);
  for (int i = 0; i < 60; ++i) {
    const std::vector<float> g = {valid->goals[2 * i], valid->goals[2 * i + 1]};
    (*env)->Reset(0);
    EXPECT_EQ((*env)->IsValidGoal(g), std::optional<bool>(true)) << "episode " << i;
  }
  // Uniform: all logits 0 (whatever they held), values 0.
  std::vector<float> logits(static_cast<size_t>(2 * uniform->num_actions()), 5.f), values(2, 5.f), state;
  std::vector<uint8_t> obs(2 * static_cast<size_t>((*env)->spec().obs_size())), start(2, 1);
  std::vector<float> goals(4, 1.f);
  uniform->Step(obs, goals, start, state, logits, values);
  EXPECT_EQ(logits, std::vector<float>(logits.size(), 0.f));
  EXPECT_EQ(values, std::vector<float>(2, 0.f));
}

// A policy that prefers one action by a margin of 1 in its logits and knows nothing else.
class Prefers final : public SolverPolicy {
 public:
  Prefers(int num_actions, int preferred) : num_actions_(num_actions), preferred_(preferred) {}
  int state_size() const override { return 0; }
  int num_actions() const override { return num_actions_; }
  uint64_t layout_hash() const override { return 0; }
  size_t num_params() const override { return 0; }
  Status Load(std::span<const float>, uint64_t) override { return Status::Ok(); }
  void Step(std::span<const uint8_t>, std::span<const float>, std::span<const uint8_t>, std::span<float>,
            std::span<float> logits, std::span<float> values) override {
    for (size_t i = 0; i < logits.size(); ++i) {
      logits[i] = static_cast<int>(i % static_cast<size_t>(num_actions_)) == preferred_ ? 1.f : 0.f;
    }
    std::fill(values.begin(), values.end(), 0.f);
  }

 private:
  int num_actions_, preferred_;
};

// --temperature: 1 is the policy as trained (the default call); towards 0 the actions become
// the most likely one's, so a tiny temperature and 0 play the same episodes alike, and unlike 1.
TEST(EvaluateSolverTest, TemperatureScalesTheLogitsAndZeroIsTheMostLikelyAction) {
  Config cfg;
  ASSERT_TRUE(cfg.Set("env.name", "location2d").ok());
  ASSERT_TRUE(cfg.Set("actor.num_envs", "4").ok());
  auto env = env::MakeEnv("location2d", {});
  ASSERT_TRUE(env.ok());
  // 200 episodes of a policy that prefers action 1: at temperature 0 (and 1e-3) it always takes
  // it, at 1 it takes others too, so the episodes last differently; 1e-310 (subnormal) is 0.
  Prefers policy((*env)->spec().num_actions, 1);
  auto base = EvaluateSolver(cfg, policy, 200, 11);
  auto one = EvaluateSolver(cfg, policy, 200, 11, EvalGoals::kEval, 1.0);
  auto zero = EvaluateSolver(cfg, policy, 200, 11, EvalGoals::kEval, 0.0);
  auto tiny = EvaluateSolver(cfg, policy, 200, 11, EvalGoals::kEval, 1e-3);
  ASSERT_TRUE(base.ok() && one.ok() && zero.ok() && tiny.ok()) << zero.status().message();
  EXPECT_EQ(base->succeeded, one->succeeded);
  EXPECT_EQ(base->steps, one->steps);
  EXPECT_EQ(zero->succeeded, tiny->succeeded);
  EXPECT_EQ(zero->steps, tiny->steps);
  auto subnormal = EvaluateSolver(cfg, policy, 200, 11, EvalGoals::kEval, 1e-310);
  ASSERT_TRUE(subnormal.ok());
  EXPECT_EQ(zero->succeeded, subnormal->succeeded);
  EXPECT_EQ(zero->steps, subnormal->steps);
  EXPECT_NE(zero->steps, one->steps);
  // The same episodes whatever the temperature (recorded in the order they end).
  auto episodes = [](const EvalResult& r) {
    std::vector<std::pair<float, float>> g;
    for (size_t i = 0; i + 1 < r.goals.size(); i += 2) g.emplace_back(r.goals[i], r.goals[i + 1]);
    std::sort(g.begin(), g.end());
    return g;
  };
  EXPECT_EQ(episodes(*zero), episodes(*one));
  for (double bad : {-0.5, std::nan("")}) {
    auto r = EvaluateSolver(cfg, policy, 10, 11, EvalGoals::kEval, bad);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("temperature"), std::string::npos) << r.status().message();
  }
}

}  // namespace
}  // namespace ssc::actor
