// Each setter loss does what paper section 3.3 says it does, on synthetic data: tiny nets,
// a few hundred steps, fixed seeds. Step counts are measured (see each test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "setter_learner/setter_metrics.h"
#include "setter_learner/setter_trainer.h"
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
  const float delta = o.validity_noise;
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

TEST(SetterLossesTest, InverseDensityWeightsAreOneOverQNormalisedAndClipped) {
  // q = 1, 2, 4, 8: 1/q = 8:4:2:1 (times 1/8), mean 1 -> 32/15, 16/15, 8/15, 4/15.
  const std::vector<float> log_q = {0.f, std::log(2.f), std::log(4.f), std::log(8.f)};
  const auto w = InverseDensityWeights(log_q, 10.f);
  ASSERT_EQ(w.size(), 4u);
  EXPECT_NEAR(w[0], 32.f / 15.f, 1e-5f);
  EXPECT_NEAR(w[1], 16.f / 15.f, 1e-5f);
  EXPECT_NEAR(w[3], 4.f / 15.f, 1e-5f);
  // Clipped at 1.5 of the mean, then normalised again: 1.5, 16/15, 8/15, 4/15 -> sum 3.367.
  const auto c = InverseDensityWeights(log_q, 1.5f);
  const float sum = 1.5f + 16.f / 15.f + 8.f / 15.f + 4.f / 15.f;
  EXPECT_NEAR(c[0], 1.5f * 4.f / sum, 1e-5f);
  EXPECT_NEAR(c[3], 4.f / 15.f * 4.f / sum, 1e-5f);
  // Densities far apart in log space do not overflow.
  const auto far = InverseDensityWeights(std::vector<float>{-200.f, 200.f}, 10.f);
  EXPECT_NEAR(far[0], 2.f, 1e-5f);
  EXPECT_NEAR(far[1], 0.f, 1e-5f);
  EXPECT_TRUE(InverseDensityWeights({}, 10.f).empty());
}

// Under inverse_density only the successful episodes' achieved goals are validity samples, the
// weights' effective sample size is reported, and a conditioned setter takes the same path.
TEST(SetterLossesTest, InverseDensityValiditySkipsFailuresAndRunsConditioned) {
  for (auto kind : {models::SetterConditioningKind::kNone, models::SetterConditioningKind::kResize4}) {
    const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f}, kind);
    SetterOptions o = OnlyLosses(true, false, false);
    o.validity_weighting = ValidityWeighting::kInverseDensity;
    SetterTrainer t(net, TinyJudge(net), o, 1);
    Rng rng(6);
    std::vector<SetterExample> batch;
    int successes = 0;
    for (int i = 0; i < 40; ++i) {
      const bool success = i % 3 == 0;
      SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), success, rng);
      e.has_achieved_goal = i % 5 != 0;  // some episodes have none (alchemy: nothing picked up)
      if (e.has_achieved_goal) e.achieved_goal = testing::UniformGoal(net, rng);
      successes += success && e.has_achieved_goal;
      batch.push_back(e);
    }
    const SetterLossStats st = t.TrainSetter(batch);
    EXPECT_EQ(st.validity_samples, successes);
    ASSERT_TRUE(st.validity && st.validity_ess);
    EXPECT_TRUE(std::isfinite(*st.validity));
    EXPECT_GT(*st.validity_ess, 0.f);
    EXPECT_LE(*st.validity_ess, 1.f + 1e-6f);
    // A batch without a success has no validity sample (and no loss to step on).
    for (auto& e : batch) e.success = false;
    const SetterLossStats none = t.TrainSetter(batch);
    EXPECT_EQ(none.validity_samples, 0);
    EXPECT_FALSE(none.validity.has_value());
  }
}

// The loop the setter learner runs: the episodes' goals come from the setter itself, the solver
// reaches every goal with g0 in [0.1, 0.9] (the achieved goal is the goal) and from the others
// ends on that region's nearest edge. A setter first fit to the region's left part
// (g0 in [0.1, 0.4]) keeps that share under the paper's validity, since any law on the reached
// region is a fixed point; weighted by the inverse of its density, validity moves it to the
// uniform law on the region, where g0 in [0.5, 0.9] holds half of the mass. No validity noise:
// its one-sided xi ~ U(0, delta) would move every goal right each time it is refit. Measured
// share of [0.5, 0.9]: 0.053 at the start; after 100 loop steps 0.062 (achieved), 0.526
// (inverse density); after 500, 0.081 and 0.601.
TEST(SetterLossesTest, InverseDensityValidityFitsTheReachedRegionNotTheSettersOwnLaw) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions paper = OnlyLosses(true, false, false);
  paper.validity_noise = 0.f;  // no drift: the loop alone moves the law
  // The start: the paper's validity fit to the region's left part, goals = achieved goals.
  SetterTrainer start(net, TinyJudge(net), paper, 1);
  Rng rng(4);
  for (int step = 0; step < 300; ++step) {
    std::vector<SetterExample> batch;
    for (int i = 0; i < 64; ++i) {
      SetterExample e = MakeExample(net, {static_cast<float>(rng.Uniform(0.1, 0.4)), rng.UniformF()}, true, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = e.goal;
      batch.push_back(e);
    }
    start.TrainSetter(batch);
  }
  const nn::Checkpoint fitted = start.MakeCheckpoint();
  const auto share_right = [](SetterTrainer& t, Rng& r) {
    const auto s = SampleSetter(t, 2000, r);
    int right = 0;
    for (size_t i = 0; i < s.f.size(); ++i) right += s.goals[2 * i] >= 0.5f && s.goals[2 * i] <= 0.9f;
    return static_cast<double>(right) / static_cast<double>(s.f.size());
  };
  const auto loop = [&](ValidityWeighting weighting, int steps) {
    SetterOptions o = paper;
    o.validity_weighting = weighting;
    SetterTrainer t(net, TinyJudge(net), o, 1);
    SSC_CHECK(t.Restore(fitted).ok());
    Rng r(5);
    for (int step = 0; step < steps; ++step) {
      const auto s = SampleSetter(t, 64, r);
      std::vector<SetterExample> batch;
      for (int i = 0; i < 64; ++i) {
        const float x = s.goals[2 * static_cast<size_t>(i)], y = s.goals[2 * static_cast<size_t>(i) + 1];
        SetterExample e = MakeExample(net, {x, y}, x >= 0.1f && x <= 0.9f, r);
        e.feasibility = s.f[static_cast<size_t>(i)];
        e.has_achieved_goal = true;
        e.achieved_goal = {std::clamp(x, 0.1f, 0.9f), y};
        batch.push_back(e);
      }
      t.TrainSetter(batch);
    }
    return share_right(t, r);
  };
  Rng r0(5);
  const double before = share_right(start, r0);
  const double achieved = loop(ValidityWeighting::kAchieved, 100), weighted = loop(ValidityWeighting::kInverseDensity, 100);
  EXPECT_LT(before, 0.1);
  EXPECT_LT(achieved, 0.15) << "the paper's validity keeps the setter's own share";
  EXPECT_GT(weighted, 0.35) << "inverse-density validity moves to the uniform law on the reached region";
  EXPECT_LT(weighted, 0.7);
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
  JudgeStepStats last;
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
  EXPECT_GT(last.accuracy, 0.8f);
  ASSERT_TRUE(last.auc.has_value());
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
    ASSERT_TRUE(st.wasserstein.has_value());
    ASSERT_TRUE(st.setter.desirability.has_value());
    ASSERT_FALSE(st.setter.feasibility.has_value());
  }
  const double after = mean_distance();
  const double w_after = critic_estimate();
  EXPECT_LT(after, 0.3 * before) << before << " -> " << after;
  EXPECT_GT(w_before, 0.0);
  EXPECT_LT(w_after, 0.5 * w_before) << w_before << " -> " << w_after;
  // Critic parameters stay clipped.
  for (float v : t.critic_store().values()) EXPECT_LE(std::abs(v), o.critic_clip);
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
    for (std::optional<float> v : {std::optional<float>(st.judge.loss), st.setter.validity, st.setter.feasibility,
                                   st.setter.coverage, st.setter.desirability, st.wasserstein,
                                   std::optional<float>(st.setter.total), std::optional<float>(st.setter.entropy)}) {
      ASSERT_TRUE(v.has_value());
      ASSERT_TRUE(std::isfinite(*v)) << "step " << step;
      EXPECT_LT(std::abs(*v), 5e3f) << "step " << step;
    }
  }
  for (auto* store : {&t.setter_store(), &t.judge_store(), &t.critic_store()})
    for (float v : store->values()) ASSERT_TRUE(std::isfinite(v));
}

}  // namespace
}  // namespace ssc::setter
