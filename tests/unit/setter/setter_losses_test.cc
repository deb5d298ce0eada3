// Each setter loss does what paper section 3.3 says it does, on synthetic data: tiny nets,
// a few hundred steps, fixed seeds. Step counts are measured (see each test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "setter_learner/setter_metrics.h"
#include "setter_learner/setter_trainer.h"
#include "setter_learner/terms/desirability.h"
#include "setter_learner/terms/validity.h"
#include "tests/unit/setter/setter_test_util.h"

namespace ssc::setter {
namespace {

using testing::Entropy;
using testing::MakeExample;
using testing::OnlyLosses;
using testing::SampleSetter;
using testing::TinyJudge;
using testing::TinyNet;

// Validity alone: achieved goals uniform in [0.6, 0.9] x [0.1, 0.4] (the given goals are
// anywhere) pull >= 90% of the setter's samples into the region widened by the validity
// noise delta (the support of g + xi). Measured: 0.96 after 300 steps.
TEST(SetterLossesTest, ValidityMovesSamplesIntoTheAchievedRegion) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions o = OnlyLosses(true, false, false);
  SetterTrainer t(net, TinyJudge(net), o, 1);
  Rng rng(2);
  const float delta = o.term<ValidityOptions>().noise;
  for (int step = 0; step < 300; ++step) {
    std::vector<SetterExample> batch;
    for (int i = 0; i < 64; ++i) {
      SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), false, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = {static_cast<float>(rng.Uniform(0.6, 0.9)), static_cast<float>(rng.Uniform(0.1, 0.4))};
      batch.push_back(e);
    }
    t.Step(batch);
  }
  const auto s = SampleSetter(t, 2000, rng);
  int inside = 0;
  for (size_t i = 0; i < s.f.size(); ++i) {
    const float x = s.goals[2 * i], y = s.goals[2 * i + 1];
    inside += x >= 0.6f && x <= 0.9f + delta && y >= 0.1f && y <= 0.4f + delta;
  }
  EXPECT_GE(inside, 0.9 * static_cast<double>(s.f.size())) << inside << " of " << s.f.size();
}

// Coverage alone raises the setter's entropy to the uniform maximum of the box
// log(4 * 1) = 1.386 nats. Initial (atan of a near-identity flow): 0.87; measured after 600
// steps: 1.31 (1.04 after 200).
TEST(SetterLossesTest, CoverageRaisesEntropyTowardUniform) {
  const auto net = TinyNet({-2.f, 0.f}, {2.f, 1.f});
  SetterTrainer t(net, TinyJudge(net), OnlyLosses(false, false, true), 3);
  Rng rng(4);
  const double before = Entropy(SampleSetter(t, 4000, rng));
  std::vector<SetterExample> batch;
  for (int i = 0; i < 64; ++i) batch.push_back(MakeExample(net, testing::UniformGoal(net, rng), false, rng));
  for (int step = 0; step < 600; ++step) t.Step(batch);
  const double after = Entropy(SampleSetter(t, 4000, rng));
  EXPECT_NEAR(t.uniform_entropy(), std::log(4.0), 1e-6);
  EXPECT_LT(before, t.uniform_entropy() - 0.3);
  EXPECT_GT(after, t.uniform_entropy() - 0.1) << "before " << before;
  // Monte-Carlo error aside, no density on the box has more entropy than the uniform one.
  EXPECT_LT(after, t.uniform_entropy() + 0.05);
}

// With a fixed judge J(g) = 4 - 8 g0 (never trained: TrainSetter only), feasibility and
// coverage make the goals set for f = 0.25, 0.5, 0.75 have mean judged feasibility
// sigmoid(J) within 0.1 of f. Measured after 300 steps: 0.23, 0.53, 0.81.
TEST(SetterLossesTest, FeasibilityMatchesAFixedJudge) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), OnlyLosses(false, true, true), 5);
  testing::SetLinearJudge(t, 4.f, -8.f);
  Rng rng(6);
  std::vector<SetterExample> batch;
  for (int i = 0; i < 64; ++i) batch.push_back(MakeExample(net, testing::UniformGoal(net, rng), false, rng));
  for (int step = 0; step < 300; ++step) t.TrainSetter(batch);
  for (float f : {0.25f, 0.5f, 0.75f}) {
    const auto s = SampleSetter(t, 2000, rng, f);
    const auto logits = t.JudgeLogits(s.goals, {});
    double mean = 0;
    for (size_t i = 0; i < logits.size(); ++i) {
      EXPECT_NEAR(logits[i], 4.f - 8.f * s.goals[2 * i], 1e-4f);  // the judge is the synthetic one
      mean += 1.0 / (1.0 + std::exp(-logits[i]));
    }
    mean /= static_cast<double>(logits.size());
    EXPECT_NEAR(mean, f, 0.1) << "f " << f;
  }
}

// The judge learns a synthetic feasibility function of the goal (success iff the goal lies
// in a disk of radius 0.3 around (0.3, 0.6)): AUC on fresh goals >= 0.9. Measured: 0.999
// after 1000 steps (0.88 after 300).
TEST(SetterLossesTest, JudgeLearnsASyntheticFeasibility) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterTrainer t(net, TinyJudge(net), OnlyLosses(false, false, true), 7);
  Rng rng(8);
  auto feasible = [](const std::vector<float>& g) {
    return std::hypot(g[0] - 0.3f, g[1] - 0.6f) < 0.3f;
  };
  NamedScalars last;
  for (int step = 0; step < 1000; ++step) {
    std::vector<SetterExample> batch;
    for (int i = 0; i < 64; ++i) {
      auto g = testing::UniformGoal(net, rng);
      const bool ok = feasible(g);
      batch.push_back(MakeExample(net, std::move(g), ok, rng));
    }
    last = t.TrainJudge(batch);
  }
  std::vector<float> goals, labels;
  for (int i = 0; i < 2000; ++i) {
    auto g = testing::UniformGoal(net, rng);
    labels.push_back(feasible(g) ? 1.f : 0.f);
    goals.insert(goals.end(), g.begin(), g.end());
  }
  const auto auc = BinaryAuc(t.JudgeLogits(goals, {}), labels);
  ASSERT_TRUE(auc.has_value());
  EXPECT_GE(*auc, 0.9);
  EXPECT_GT(*last.Find("judge.accuracy"), 0.8);
  ASSERT_TRUE(last.Has("judge.auc"));
}

// Desirability (beta = 1) with coverage against desired goals ~ N((0.8, 0.75), 0.05^2). The
// critic's Wasserstein estimate, each time measured after 100 critic-only steps against a
// frozen setter, falls from the initial setter to the trained one, and the setter's mean
// moves toward the desired mean: the sign check (minimising beta * E[D(S)] moves the setter
// toward the desired goals, not away). Desirability alone collapses the setter to a point
// (entropy -7 nats after 300 steps, measured) where one clipped critic step per setter step
// stalls, 0.23 from the desired mean; the paper pairs it with the other losses. Measured with
// Adam 1e-3, 300 joint steps: distance 0.39 -> 0.04, estimate 3.1 -> 0.28.
TEST(SetterLossesTest, DesirabilityMovesTheSetterTowardTheDesiredGoals) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions o = OnlyLosses(false, false, /*coverage=*/true, /*desirability=*/true);
  o.adam.learning_rate = 1e-3f;
  SetterTrainer t(net, TinyJudge(net), o, 9);
  Rng rng(10);
  auto mean_distance = [&] {
    const auto s = SampleSetter(t, 2000, rng);
    double mx = 0, my = 0;
    for (size_t i = 0; i < s.f.size(); ++i) {
      mx += s.goals[2 * i];
      my += s.goals[2 * i + 1];
    }
    const double n = static_cast<double>(s.f.size());
    return std::hypot(mx / n - 0.8, my / n - 0.75);
  };
  auto batch = [&] {
    std::vector<SetterExample> b;
    for (int i = 0; i < 64; ++i) {
      SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), false, rng);
      e.desired_goal = {static_cast<float>(std::clamp(0.8 + 0.05 * rng.Normal(), 0.0, 1.0)),
                        static_cast<float>(std::clamp(0.75 + 0.05 * rng.Normal(), 0.0, 1.0))};
      b.push_back(e);
    }
    return b;
  };
  // The estimate of a critic trained against the current (frozen) setter: mean of the last 20.
  auto critic_estimate = [&] {
    double w = 0;
    for (int step = 0; step < 100; ++step) {
      const float v = t.TrainCritic(batch());
      if (step >= 80) w += v / 20.0;
    }
    return w;
  };
  const double before = mean_distance();
  const double w_before = critic_estimate();
  for (int step = 0; step < 300; ++step) {
    const auto st = t.Step(batch());
    ASSERT_TRUE(st.scalars.Has("wasserstein"));
    ASSERT_TRUE(st.scalars.Has("setter_loss.desirability"));
    ASSERT_FALSE(st.scalars.Has("setter_loss.feasibility"));
  }
  const double after = mean_distance();
  const double w_after = critic_estimate();
  EXPECT_LT(after, 0.3 * before) << before << " -> " << after;
  EXPECT_GT(w_before, 0.0);
  EXPECT_LT(w_after, 0.5 * w_before) << w_before << " -> " << w_after;
  // Critic parameters stay clipped.
  for (float v : t.critic_store().values()) EXPECT_LE(std::abs(v), o.term<DesirabilityOptions>().critic_clip);
}

// Goals exactly on every bound of the box (and outside it, as the validity noise makes
// them), as given goals, achieved goals and desired goals: every loss of a full step stays
// finite and moderate. Measured: validity 2.8e3 at the first step (~1e5 with the flow's
// couplings fed raw x, ~1e11 with a 1e-6 clamp), the other losses below 3.
TEST(SetterLossesTest, GoalsOnTheBoundsKeepEveryLossFinite) {
  const auto net = TinyNet({-1.f, 0.f}, {3.f, 0.5f});
  SetterOptions o = OnlyLosses(true, true, true, true);
  SetterTrainer t(net, TinyJudge(net), o, 11);
  Rng rng(12);
  std::vector<SetterExample> batch;
  const float xs[] = {-1.f, 3.f, -1.04f, 3.04f, 1.f}, ys[] = {0.f, 0.5f, -0.005f, 0.505f, 0.25f};
  for (float x : xs)
    for (float y : ys) {
      SetterExample e = MakeExample(net, {x, y}, rng.Uniform() < 0.5, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = {x, y};
      e.desired_goal = {x, y};
      ASSERT_TRUE(t.Validate(e).ok()) << t.Validate(e).message();
      batch.push_back(e);
    }
  for (int step = 0; step < 20; ++step) {
    const auto st = t.Step(batch);
    for (const char* name : {"judge.loss", "setter_loss.validity", "setter_loss.feasibility", "setter_loss.coverage",
                             "setter_loss.desirability", "wasserstein", "setter_loss.total", "setter_entropy"}) {
      const std::optional<double> v = st.scalars.Find(name);
      ASSERT_TRUE(v.has_value()) << name;
      ASSERT_TRUE(std::isfinite(*v)) << "step " << step;
      EXPECT_LT(std::abs(*v), 5e3f) << "step " << step;
    }
  }
  for (auto* store : {&t.setter_store(), &t.judge_store(), &t.critic_store()})
    for (float v : store->values()) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace ssc::setter
