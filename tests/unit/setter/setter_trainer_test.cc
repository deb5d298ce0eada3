// The setter trainer's plumbing: config, validation, checkpoints, publishing into SetterNet,
// the anti-collapse switches, metrics helpers and the replay.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <utility>

#include <fmt/format.h>

#include "common/models/setter_net.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/setter_metrics.h"
#include "setter_learner/setter_trainer.h"
#include "tests/unit/setter/setter_test_util.h"

namespace ssc::setter {
namespace {

using models::SetterConditioningKind;
using testing::Entropy;
using testing::MakeExample;
using testing::OnlyLosses;
using testing::SampleSetter;
using testing::TinyJudge;
using testing::TinyNet;

std::vector<SetterExample> RandomBatch(const models::SetterNetConfig& net, int n, Rng& rng, bool desired = false) {
  std::vector<SetterExample> batch;
  for (int i = 0; i < n; ++i) {
    SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), rng.Uniform() < 0.4, rng);
    e.has_achieved_goal = rng.Uniform() < 0.7;
    if (e.has_achieved_goal) e.achieved_goal = testing::UniformGoal(net, rng);
    if (desired) e.desired_goal = testing::UniformGoal(net, rng);
    batch.push_back(std::move(e));
  }
  return batch;
}

TEST(SetterOptionsTest, DefaultsAreThePapersAndBadValuesAreErrors) {
  Config config;
  auto o = SetterOptions::FromConfig(config);
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_FLOAT_EQ(o->adam.learning_rate, 3e-4f);
  EXPECT_TRUE(o->validity.on && o->feasibility.on && o->coverage.on);
  EXPECT_FALSE(o->desirability.on);
  EXPECT_FLOAT_EQ(o->critic_clip, 0.1f);
  EXPECT_EQ(o->loss_normalization, LossNormalization::kNone);
  EXPECT_EQ(o->entropy_floor_weight, 0.f);
  EXPECT_EQ(o->label_smoothing, 0.f);
  EXPECT_EQ(o->feasibility_form, FeasibilityForm::kGoal);
  EXPECT_EQ(o->group_from_f, 0.f);  // every f takes the configured form
  EXPECT_EQ(o->validity_weighting, ValidityWeighting::kAchieved);  // the paper's validity
  EXPECT_FLOAT_EQ(o->validity_weight_clip, 10.f);
  EXPECT_EQ(o->support_weight, 0.f);  // the support barrier is off
  EXPECT_FLOAT_EQ(o->support_radius, 0.05f);
  EXPECT_EQ(o->support_memory, 4096);
  EXPECT_EQ(o->support_outer_radius, 0.f);  // no band: the barrier grows without bound
  models::SetterEnvSpec spec{{0.f, 0.f}, {1.f, 1.f}};
  auto trainer = SetterTrainer::Create(config, spec, 1);
  ASSERT_TRUE(trainer.ok()) << trainer.status().message();
  const auto& net = (*trainer)->net_config();
  EXPECT_EQ(net.flow.blocks, 3);
  EXPECT_EQ(net.flow.highway_layers, 3);
  EXPECT_EQ(net.flow.hidden, 32);
  EXPECT_FLOAT_EQ(net.flow.feature_scale, 0.1f);
  EXPECT_EQ((*trainer)->judge_config().hidden, 64);
  EXPECT_EQ((*trainer)->judge_config().layers, 3);
  EXPECT_FLOAT_EQ((*trainer)->judge_config().feature_scale, 1e-6f);

  for (auto [key, value] : {std::pair{"setter.loss_normalization", "sometimes"}, {"setter.conditioning", "pixels"},
                            {"setter.validity_weight", "-1"}, {"judge.label_smoothing", "1"},
                            {"setter.edge_margin", "0"}, {"judge.logit_bound", "-2"},
                            {"setter.feasibility_form", "mean"}, {"setter.feasibility_group", "0"},
                            {"setter.feasibility_blend_to", "1.5"}, {"setter.validity_weighting", "uniform"},
                            {"setter.validity_weight_clip", "0.5"}, {"setter.support_weight", "-1"},
                            {"setter.support_radius", "0"}, {"setter.support_memory", "0"},
                            {"setter.support_outer_radius", "-0.1"}}) {
    Config bad;  // the schema refuses the value when it is set, naming the key
    const Status st = bad.Set(key, value);
    ASSERT_FALSE(st.ok()) << key;
    EXPECT_NE(st.message().find(key), std::string::npos) << st.message();
  }
  // Pairs of values each in range alone that are refused together, naming the key at fault:
  // the blend's bounds must rise, the band's outer radius must lie beyond the radius.
  struct Pair {
    const char *key1, *value1, *key2, *value2, *named;
  };
  for (const Pair& p : {Pair{"setter.feasibility_blend_from", "0.8", "setter.feasibility_blend_to", "0.7",
                             "setter.feasibility_blend_from"},
                        Pair{"setter.support_radius", "0.1", "setter.support_outer_radius", "0.08",
                             "setter.support_outer_radius"}}) {
    Config bad;
    ASSERT_TRUE(bad.Set(p.key1, p.value1).ok());
    ASSERT_TRUE(bad.Set(p.key2, p.value2).ok());
    const auto b = SetterOptions::FromConfig(bad);
    ASSERT_FALSE(b.ok()) << p.key2;
    EXPECT_NE(b.status().message().find(p.named), std::string::npos) << b.status().message();
  }
  Config resize;
  ASSERT_TRUE(resize.Set("setter.conditioning", "resize4").ok());
  auto r = SetterTrainer::Create(resize, spec, 1);  // no conditioning size in the spec
  ASSERT_FALSE(r.ok());
  {  // the support memory is one region for every episode: a conditioned setter is refused
    Config support;
    ASSERT_TRUE(support.Set("setter.conditioning", "resize4").ok());
    ASSERT_TRUE(support.Set("setter.support_weight", "1").ok());
    models::SetterEnvSpec cspec = spec;
    cspec.conditioning_size = 6;
    auto s = SetterTrainer::Create(support, cspec, 1);
    ASSERT_FALSE(s.ok());
    EXPECT_NE(s.status().message().find("setter.support_weight > 0 needs setter.conditioning=none"), std::string::npos)
        << s.status().message();
  }
}

TEST(SetterTrainerTest, ValidateRejectsMalformedExamples) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f}, SetterConditioningKind::kResize4);
  SetterTrainer t(net, TinyJudge(net), OnlyLosses(true, true, true, true), 1);
  Rng rng(1);
  SetterExample good = MakeExample(net, {0.5f, 0.5f}, true, rng);
  good.desired_goal = {0.1f, 0.2f};
  EXPECT_TRUE(t.Validate(good).ok());
  auto expect_bad = [&](SetterExample e, const char* what) {
    const Status s = t.Validate(e);
    EXPECT_FALSE(s.ok()) << what;
    EXPECT_NE(s.message().find(what), std::string::npos) << s.message();
  };
  SetterExample e = good;
  e.goal = {0.5f};
  expect_bad(e, "goal");
  e = good;
  e.goal[1] = std::nanf("");
  expect_bad(e, "goal");
  e = good;
  e.has_achieved_goal = true;
  expect_bad(e, "achieved");
  e = good;
  e.conditioning.pop_back();
  expect_bad(e, "conditioning");
  e = good;
  e.desired_goal.clear();
  expect_bad(e, "desired");
}

// A checkpoint (through its serialised bytes) restores a trainer of another seed so that the
// next step gives bit-identical statistics and parameters; every parameter group, optimizer
// and the RNG are covered (resnet conditioning, desirability and loss normalisation on).
TEST(SetterTrainerTest, CheckpointRoundTripGivesIdenticalNextStep) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f}, SetterConditioningKind::kResnet);
  SetterOptions o = OnlyLosses(true, true, true, true);
  o.loss_normalization = LossNormalization::kAll;
  SetterTrainer a(net, TinyJudge(net), o, 21);
  Rng rng(22);
  for (int i = 0; i < 3; ++i) a.Step(RandomBatch(net, 16, rng, true));
  const auto bytes = nn::SerializeCheckpoint(a.MakeCheckpoint());
  const auto next = RandomBatch(net, 16, rng, true);
  const SetterStepStats sa = a.Step(next);

  SetterTrainer b(net, TinyJudge(net), o, 99);
  auto ckpt = nn::ParseCheckpoint(bytes);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  ASSERT_TRUE(b.Restore(*ckpt).ok());
  EXPECT_EQ(b.steps(), 3);
  const SetterStepStats sb = b.Step(next);
  EXPECT_EQ(sa.step, sb.step);
  EXPECT_EQ(sa.judge.loss, sb.judge.loss);
  EXPECT_EQ(sa.wasserstein, sb.wasserstein);
  EXPECT_EQ(sa.setter.total, sb.setter.total);
  EXPECT_EQ(sa.setter.validity, sb.setter.validity);
  EXPECT_EQ(sa.setter.feasibility, sb.setter.feasibility);
  const auto ca = a.MakeCheckpoint(), cb = b.MakeCheckpoint();
  EXPECT_EQ(ca.params, cb.params);
  EXPECT_EQ(ca.optimizer_slots, cb.optimizer_slots);
  EXPECT_EQ(ca.counters, cb.counters);

  // A trainer of another layout, or of the same layout under another squash scale (another
  // density), refuses the checkpoint with a message naming why and is left as it was.
  auto expect_refused = [&](const models::SetterNetConfig& other, const std::string& why) {
    SetterTrainer c(other, TinyJudge(other), o, 5);
    const auto before = c.MakeCheckpoint();
    const Status s = c.Restore(*ckpt);
    EXPECT_FALSE(s.ok());
    EXPECT_NE(s.message().find(why), std::string::npos) << s.message();
    EXPECT_EQ(c.MakeCheckpoint().params, before.params);
    EXPECT_EQ(c.steps(), 0);
  };
  auto other_net = net;
  other_net.flow.hidden = 8;
  expect_refused(other_net, "layout");
  auto other_scale = net;
  other_scale.flow.squash_scale = 2.f;
  expect_refused(other_scale, "written with setter.squash_scale=1, this config has setter.squash_scale=2");
  // A checkpoint from before the constants were recorded still restores.
  auto legacy = *ckpt;
  legacy.metadata = "setter";
  SetterTrainer e(net, TinyJudge(net), o, 6);
  EXPECT_TRUE(e.Restore(legacy).ok());
  EXPECT_EQ(e.steps(), 3);
}

// What the setter learner publishes its parameters under, and what an actor's subscriber
// expects: the flow's fixed constants and the goal box, which the layout hash does not see. The
// checkpoint's metadata keeps its format (checkpoints written before still restore).
TEST(SetterTrainerTest, PublishedModelNameCarriesTheConstantsAndTheGoalBox) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f});
  EXPECT_EQ(net.ParamsModel(),
            "setter setter.squash_scale=1 setter.edge_margin=0.00999999978 setter.feature_scale=0.100000001 "
            "goal_box=0:2,-1:1");
  auto other = net;
  other.flow.squash_scale = 2.f;
  EXPECT_NE(other.ParamsModel(), net.ParamsModel());
  other = net;
  other.flow.high[1] = 2.f;
  EXPECT_NE(other.ParamsModel(), net.ParamsModel());

  SetterTrainer t(net, TinyJudge(net), OnlyLosses(true, true, true), 1);
  EXPECT_EQ(t.MakeCheckpoint().metadata,
            "setter setter.squash_scale=1 setter.edge_margin=0.00999999978 setter.feature_scale=0.100000001 "
            "judge.feature_scale=" + fmt::format("{:.9g}", static_cast<double>(TinyJudge(net).feature_scale)));
}

// The group form on a conditioned setter (each group takes its first row's episode) with
// batches that are a multiple of the group, ragged (13 = 3 groups of 4 + 1 row on its own)
// and smaller than one group: every loss is finite and the parameters move.
TEST(SetterTrainerTest, GroupFeasibilityHandlesConditioningAndRaggedBatches) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f}, SetterConditioningKind::kResize4);
  SetterOptions o = OnlyLosses(true, true, true);
  o.feasibility_form = FeasibilityForm::kGroup;
  o.feasibility_group = 4;
  SetterTrainer t(net, TinyJudge(net), o, 23);
  Rng rng(24);
  for (int n : {16, 13, 3, 1}) {
    const auto values = [&] { return std::vector<float>(t.setter_store().values().begin(), t.setter_store().values().end()); };
    const std::vector<float> before = values();
    const SetterStepStats st = t.Step(RandomBatch(net, n, rng, false));
    ASSERT_TRUE(st.setter.feasibility.has_value()) << n;
    EXPECT_TRUE(std::isfinite(*st.setter.feasibility)) << n;
    EXPECT_GE(*st.setter.feasibility, 0.f) << n;
    EXPECT_TRUE(std::isfinite(st.setter.total)) << n;
    EXPECT_NE(values(), before) << n;
  }
}

// The blend form is exactly the paper's per-goal form while the judge says the solver rarely
// reaches its achieved goals on demand (mean sigmoid J below blend_from), exactly the group
// form once it says it always does (above blend_to), and in between weighs the group form by
// the linear ramp it reports. Same seed, same batches: the parameters after 3 steps are equal.
TEST(SetterTrainerTest, BlendFeasibilityIsTheGoalFormBeforeMasteryAndTheGroupFormAfter) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  auto make = [&](FeasibilityForm form, float judge_bias) {
    SetterOptions o = OnlyLosses(true, true, true);
    o.feasibility_form = form;
    o.feasibility_group = 4;
    o.blend_from = 0.3f;
    o.blend_to = 0.7f;
    auto t = std::make_unique<SetterTrainer>(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), o, 71);
    testing::SetAbsJudge(*t, judge_bias, -4.f);  // J = bias at g0 = 0.5, lower away from it
    return t;
  };
  // Achieved goals at g0 = 0.5: the judge's mean success there is sigmoid(bias).
  auto batch = [&](Rng& rng) {
    std::vector<SetterExample> b;
    for (int i = 0; i < 16; ++i) {
      SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), i % 2 == 0, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = {0.5f, rng.UniformF()};
      b.push_back(std::move(e));
    }
    return b;
  };
  auto params = [](SetterTrainer& t) { return std::vector<float>(t.setter_store().values().begin(), t.setter_store().values().end()); };
  for (const auto& [bias, reference] : {std::pair{-3.f, FeasibilityForm::kGoal}, std::pair{3.f, FeasibilityForm::kGroup}}) {
    SCOPED_TRACE(bias);
    auto blend = make(FeasibilityForm::kBlend, bias), ref = make(reference, bias);
    Rng r1(72), r2(72);
    for (int step = 0; step < 3; ++step) {
      const SetterLossStats sb = blend->TrainSetter(batch(r1)), sr = ref->TrainSetter(batch(r2));
      ASSERT_TRUE(sb.achieved_feasibility.has_value() && sb.blend.has_value());
      EXPECT_NEAR(*sb.achieved_feasibility, 1.f / (1.f + std::exp(-bias)), 1e-5f);
      EXPECT_EQ(*sb.blend, bias < 0.f ? 0.f : 1.f);
      EXPECT_FALSE(sr.blend.has_value());
      EXPECT_EQ(*sb.feasibility, *sr.feasibility);
    }
    EXPECT_EQ(params(*blend), params(*ref));
  }
  // A batch without achieved goals keeps the last weight, across a checkpoint too.
  {
    auto t = make(FeasibilityForm::kBlend, 3.f);
    Rng r(74);
    ASSERT_EQ(*t->TrainSetter(batch(r)).blend, 1.f);
    auto restored = make(FeasibilityForm::kBlend, 3.f);
    ASSERT_TRUE(restored->Restore(t->MakeCheckpoint()).ok());
    std::vector<SetterExample> none = batch(r);
    for (SetterExample& e : none) e.has_achieved_goal = false;
    const SetterLossStats sn = restored->TrainSetter(none);
    EXPECT_FALSE(sn.achieved_feasibility.has_value());
    EXPECT_EQ(*sn.blend, 1.f);
  }
  // sigmoid(0) = 0.5: half-way up the ramp from 0.3 to 0.7.
  auto mid = make(FeasibilityForm::kBlend, 0.f);
  Rng r3(73);
  const SetterLossStats sm = mid->TrainSetter(batch(r3));
  EXPECT_NEAR(*sm.blend, 0.5f, 1e-5f);
  EXPECT_TRUE(std::isfinite(*sm.feasibility));
}

// What the trainer publishes loads into the actor's SetterNet, which then generates the same
// goals as the trainer's setter for the same (z, f, conditioning), and Sample draws its z
// from the given RNG.
TEST(SetterTrainerTest, PublishedBlobLoadsIntoSetterNetAndGeneratesTheSameGoals) {
  for (auto kind : {SetterConditioningKind::kNone, SetterConditioningKind::kResize4, SetterConditioningKind::kResnet}) {
    SCOPED_TRACE(models::SetterConditioningName(kind));
    const auto net = TinyNet({0.f, -1.f, 2.f}, {2.f, 1.f, 5.f}, kind);
    SetterTrainer t(net, TinyJudge(net), OnlyLosses(true, true, true), 31);
    Rng rng(32);
    for (int i = 0; i < 3; ++i) t.Step(RandomBatch(net, 16, rng));
    models::SetterNet s(net);
    const auto blob = t.PublishBlob();
    EXPECT_EQ(s.num_params(), blob.size());
    EXPECT_EQ(s.layout_hash(), t.publish_layout_hash());
    ASSERT_TRUE(s.Load(blob, t.publish_layout_hash()).ok());
    const auto episodes = RandomBatch(net, 8, rng);
    std::vector<float> z(8 * 3), f(8);
    for (float& v : z) v = static_cast<float>(rng.Normal());
    for (float& v : f) v = static_cast<float>(rng.Uniform(0.01, 0.99));
    const auto conditioning = kind == SetterConditioningKind::kNone ? std::span<const SetterExample>()
                                                                    : std::span<const SetterExample>(episodes);
    std::vector<float> lp;
    const auto goals = t.Generate(z, f, conditioning, &lp);
    for (int i = 0; i < 8; ++i) {
      std::vector<float> g(3);
      const float log_prob = s.Generate(f[static_cast<size_t>(i)], std::span<const float>(z).subspan(3 * static_cast<size_t>(i), 3),
                                        episodes[static_cast<size_t>(i)].conditioning,
                                        episodes[static_cast<size_t>(i)].first_observation, g);
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(g[static_cast<size_t>(k)], goals[static_cast<size_t>(3 * i + k)], 1e-5f);
      EXPECT_NEAR(log_prob, lp[static_cast<size_t>(i)], 1e-3f);
    }
    Rng r1(77), r2(77);
    std::vector<float> sampled(3), direct(3), zz(3);
    s.Sample(0.3f, episodes[0].conditioning, episodes[0].first_observation, r1, sampled);
    for (float& v : zz) v = static_cast<float>(r2.Normal());
    s.Generate(0.3f, zz, episodes[0].conditioning, episodes[0].first_observation, direct);
    EXPECT_EQ(sampled, direct);
    // A blob of another layout is refused.
    EXPECT_FALSE(s.Load(blob, t.publish_layout_hash() ^ 1).ok());
    EXPECT_FALSE(s.Load(std::span<const float>(blob).first(blob.size() - 1), t.publish_layout_hash()).ok());
  }
}

// Remedy (a): bounded judge logits stay inside (-b, b) however far training on successes
// only pushes them; label smoothing e makes that training converge to logit(1 - e/2)
// instead of growing. Measured after 300 all-success steps: unbounded mean logit 10.3,
// bounded (b = 3) 2.99, smoothed (e = 0.1) 2.94 (logit 0.95 = 2.94).
TEST(SetterRemediesTest, BoundedLogitsAndLabelSmoothingLimitASaturatedJudge) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  auto train = [&](float bound, float smoothing) {
    auto judge = TinyJudge(net);
    judge.logit_bound = bound;
    SetterOptions o = OnlyLosses(false, false, true);
    o.label_smoothing = smoothing;
    SetterTrainer t(net, judge, o, 41);
    Rng rng(42);
    JudgeStepStats st;
    for (int step = 0; step < 300; ++step) {
      std::vector<SetterExample> batch;
      for (int i = 0; i < 64; ++i) batch.push_back(MakeExample(net, testing::UniformGoal(net, rng), true, rng));
      st = t.TrainJudge(batch);
    }
    std::vector<float> goals;
    for (int i = 0; i < 500; ++i) {
      const auto g = testing::UniformGoal(net, rng);
      goals.insert(goals.end(), g.begin(), g.end());
    }
    for (float g : {-50.f, 50.f}) goals.insert(goals.end(), {g, g});  // far outside: raw logits are huge
    return t.JudgeLogits(goals, {});
  };
  auto mean = [](const std::vector<float>& v) {
    double m = 0;
    for (size_t i = 0; i + 2 < v.size(); ++i) m += v[i];
    return m / static_cast<double>(v.size() - 2);
  };
  const auto plain = train(0.f, 0.f), bounded = train(3.f, 0.f), smoothed = train(0.f, 0.1f);
  EXPECT_GT(mean(plain), 5.0);
  for (float v : bounded) EXPECT_LE(std::abs(v), 3.f);
  EXPECT_GT(mean(bounded), 2.5);
  EXPECT_NEAR(mean(smoothed), std::log(0.95 / 0.05), 0.3);
}

// Remedies (b) and (c) against the collapse after mastery: a saturated synthetic judge
// J(g) = 6 - 12 |g0 - 0.5| (+6 inside, 0 on the g0 edges). The paper's feasibility +
// coverage fold the setter's mass onto the edges (entropy far below the uniform 0 nats);
// normalising the feasibility loss by its running magnitude, or the entropy floor, keep it
// near uniform. Measured after 300 steps: paper -1.85, normalised (feasibility or all: the
// coverage loss is below 1 nat, so "all" leaves it alone) -0.51, floor (gap 0.5, weight 100)
// -0.61.
TEST(SetterRemediesTest, NormalisationAndEntropyFloorPreventCollapseOnASaturatedJudge) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  auto run = [&](LossNormalization norm, float floor_weight) {
    SetterOptions o = OnlyLosses(false, true, true);
    o.loss_normalization = norm;
    o.entropy_floor_weight = floor_weight;
    o.entropy_floor_gap = 0.5f;
    SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), o, 51);
    testing::SetAbsJudge(t, 6.f, -12.f);
    Rng rng(52);
    std::vector<SetterExample> batch;
    for (int i = 0; i < 64; ++i) batch.push_back(MakeExample(net, testing::UniformGoal(net, rng), true, rng));
    for (int step = 0; step < 300; ++step) t.TrainSetter(batch);
    const std::vector<float> probe = {0.5f, 0.3f, 0.f, 0.3f, 0.25f, 0.9f};
    const auto j = t.JudgeLogits(probe, {});
    EXPECT_NEAR(j[0], 6.f, 1e-4f);
    EXPECT_NEAR(j[1], 0.f, 1e-4f);
    EXPECT_NEAR(j[2], 3.f, 1e-4f);
    return Entropy(SampleSetter(t, 4000, rng));
  };
  const double paper = run(LossNormalization::kNone, 0.f);
  const double normalised = run(LossNormalization::kFeasibility, 0.f);
  const double floored = run(LossNormalization::kNone, 100.f);
  const double all = run(LossNormalization::kAll, 0.f);
  EXPECT_LT(paper, -1.0);
  EXPECT_GT(normalised, -0.75) << "paper " << paper;
  EXPECT_GT(all, -0.75) << "paper " << paper;
  EXPECT_GT(floored, -0.5 - 0.2) << "paper " << paper;
}

// Remedy (d), the group form of the feasibility loss, on a mastered "room": a fixed judge
// J(g) = 6 - 24 |g0 - 0.5| (+6 on the room g0 in [0.25, 0.75], where the solver always
// succeeds, -6 at the box's g0 edges), achieved goals uniform on the room. The paper's
// per-goal form can meet f only where J = logit f, on two thin strips at the room's edge;
// the group form meets f on average with a mixture of room and outside goals, so the goals
// for f = 0.25, 0.5, 0.75 are calibrated (mean sigmoid J within 0.1 of f) and at f = 0.5 they
// cover the room's 10 x 10 cells (each >= 0.2% of the mass). Feasibility weight 3 (against
// validity's pull into the room). Measured after 1000 steps: paper 0.27 0.51 0.78, 24 cells;
// group 0.30 0.56 0.79, 99 cells.
TEST(SetterRemediesTest, GroupFeasibilityCoversAMasteredRoomAndStaysCalibrated) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  struct Outcome {
    std::vector<double> mean_success;
    int covered = 0;
  };
  auto run = [&](FeasibilityForm form) {
    SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), testing::RoomOptions(form), 61);
    testing::SetAbsJudge(t, 6.f, -24.f);
    Rng rng(62);
    testing::TrainSetterOnRoom(t, net, rng, 1000, 0.25, 0.75);
    const std::vector<float> probe = {0.5f, 0.3f, 0.25f, 0.3f, 0.f, 0.9f};
    const auto j = t.JudgeLogits(probe, {});
    EXPECT_NEAR(j[0], 6.f, 1e-4f);
    EXPECT_NEAR(j[1], 0.f, 1e-4f);
    EXPECT_NEAR(j[2], -6.f, 1e-4f);
    Outcome out;
    for (float f : {0.25f, 0.5f, 0.75f}) {
      const auto smp = SampleSetter(t, 4000, rng, f);
      const auto logits = t.JudgeLogits(smp.goals, {});
      double mean = 0;
      for (float l : logits) mean += 1.0 / (1.0 + std::exp(-l));
      out.mean_success.push_back(mean / static_cast<double>(logits.size()));
      if (f != 0.5f) continue;
      std::vector<int> cells(100, 0);
      for (size_t i = 0; i < smp.f.size(); ++i) {
        const float x = smp.goals[2 * i], y = smp.goals[2 * i + 1];
        if (x < 0.25f || x >= 0.75f || y < 0.f || y >= 1.f) continue;
        ++cells[static_cast<size_t>(static_cast<int>((x - 0.25f) / 0.05f) * 10 + static_cast<int>(y / 0.1f))];
      }
      for (int c : cells) out.covered += c >= 0.002 * 4000;
    }
    return out;
  };
  const Outcome paper = run(FeasibilityForm::kGoal), group = run(FeasibilityForm::kGroup);
  EXPECT_NEAR(group.mean_success[0], 0.25, 0.1);
  EXPECT_NEAR(group.mean_success[1], 0.5, 0.1);
  EXPECT_NEAR(group.mean_success[2], 0.75, 0.1);
  EXPECT_GE(group.covered, 90);
  EXPECT_LT(paper.covered, 50);
}

// A room the solver is still learning: achieved goals uniform on g0 in [0, 0.6] (the room),
// a fixed judge J = 4 - 12 g0, so the room's far end (g0 ~ 0.42) is the frontier where
// J = logit 0.25, and outside the room J < -3.2. The group form can meet f = 0.25 with a
// mixture of easy room goals and goals outside the room; with setter.feasibility_group_from_f
// = 0.5 the groups below f = 0.5 keep the goal form and their goals go to the frontier, while
// f = 0.75 (group form either way) stays calibrated. Measured after 600 steps, share of the
// f = 0.25 goals outside the room: 0.34 (every f grouped) against 0.009; within 0.1 of the
// frontier: 0.32 against 0.83; mean success at f = 0.75: 0.75 and 0.77; f = 0.75 goals on
// the goal form's strip: 0.21, 0.33, and 0.54 with every group in the goal form.
TEST(SetterRemediesTest, GroupFormFromFKeepsLowFGoalsOnTheFrontierInsideTheRoom) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  struct Outcome {
    double outside = 0, frontier = 0, success_075 = 0, strip_075 = 0;
  };
  auto run = [&](float group_from_f) {
    SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), testing::RoomOptions(FeasibilityForm::kGroup, group_from_f), 71);
    testing::SetLinearJudge(t, 4.f, -12.f);
    Rng rng(72);
    testing::TrainSetterOnRoom(t, net, rng, 600, 0.0, 0.6);
    Outcome out;
    const auto low = SampleSetter(t, 4000, rng, 0.25f);
    for (size_t i = 0; i < low.f.size(); ++i) {
      const float x = low.goals[2 * i];
      out.outside += x > 0.6f;
      out.frontier += std::abs(x - 5.f / 12.f) < 0.1f;
    }
    out.outside /= 4000.0;
    out.frontier /= 4000.0;
    const auto high = SampleSetter(t, 4000, rng, 0.75f);
    for (float l : t.JudgeLogits(high.goals, {})) out.success_075 += 1.0 / (1.0 + std::exp(-l)) / 4000.0;
    // Within 0.05 of J = logit 0.75 (g0 = 0.242), where the goal form puts every f = 0.75 goal.
    for (size_t i = 0; i < high.f.size(); ++i) out.strip_075 += std::abs(high.goals[2 * i] - 0.2418f) < 0.05f;
    out.strip_075 /= 4000.0;
    return out;
  };
  const Outcome every = run(0.f), from = run(0.5f), goal = run(1.f);  // 1: every group takes the goal form
  EXPECT_LT(from.outside, 0.5 * every.outside) << every.outside << " " << from.outside;
  EXPECT_GT(from.frontier, every.frontier + 0.2) << every.frontier << " " << from.frontier;
  EXPECT_NEAR(from.success_075, 0.75, 0.1);
  EXPECT_NEAR(every.success_075, 0.75, 0.1);
  // The groups at f = 0.75 keep the group form: fewer of their goals on the J = logit 0.75
  // strip than when every group takes the goal form.
  EXPECT_LT(from.strip_075, goal.strip_075 - 0.1) << every.strip_075 << " " << from.strip_075 << " " << goal.strip_075;
}

// A threshold below every f (f stays >= 1e-6) is the blend as it was, step for step, on a
// batch whose 60 rows leave 4 outside the groups of 8 and with the blend between its forms.
TEST(SetterRemediesTest, GroupFormFromFBelowEveryFChangesNothing) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions base = testing::RoomOptions(FeasibilityForm::kBlend);
  base.batch_size = 60;
  SetterOptions low = base;
  low.group_from_f = 1e-7f;
  SetterTrainer a(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), base, 81);
  SetterTrainer b(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), low, 81);
  testing::SetLinearJudge(a, 4.f, -12.f);
  testing::SetLinearJudge(b, 4.f, -12.f);
  Rng rng(82);
  for (int step = 0; step < 5; ++step) {
    std::vector<SetterExample> batch;
    for (int i = 0; i < 60; ++i) {
      SetterExample e = MakeExample(net, testing::UniformGoal(net, rng), true, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = {static_cast<float>(rng.Uniform(0.0, 0.45)), rng.UniformF()};
      batch.push_back(std::move(e));
    }
    const SetterLossStats sa = a.TrainSetter(batch), sb = b.TrainSetter(batch);
    ASSERT_TRUE(sa.blend.has_value() && sb.blend.has_value());
    EXPECT_GT(*sa.blend, 0.f);
    EXPECT_LT(*sa.blend, 1.f);
    EXPECT_FLOAT_EQ(*sa.blend, *sb.blend);
    EXPECT_NEAR(*sa.feasibility, *sb.feasibility, 1e-5f * std::max(1.f, std::abs(*sa.feasibility))) << "step " << step;
    EXPECT_NEAR(sa.total, sb.total, 1e-5f * std::max(1.f, std::abs(sa.total))) << "step " << step;
  }
}

// The support barrier on the room of the test above (achieved goals uniform on g0 < 0.6, J =
// 4 - 12 g0, so J = logit 0.25 at g0 = 0.425, inside the room), every f in the group form. The
// group form meets f = 0.25 with a mixture of easy room goals and goals outside the room; with
// the barrier (weight 1, radius 0.05) those goals stay in the room, on its hard part, and both
// f stay calibrated. Measured after 600 steps, share of the f = 0.25 goals beyond g0 = 0.65
// (outside the barrier's radius): 0.246 against 0.044; mean judged success at f = 0.25 and
// 0.75 with the barrier: 0.249 and 0.729 (without: 0.247 and 0.751); the step's share of samples
// outside the region: 0.06.
TEST(SetterRemediesTest, SupportBarrierKeepsLowFGoalsInsideTheAchievedRegion) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  struct Outcome {
    double beyond = 0, success_025 = 0, success_075 = 0, outside_stat = -1;
  };
  auto run = [&](float weight) {
    SetterOptions o = testing::RoomOptions(FeasibilityForm::kGroup);
    o.support_weight = weight;
    SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), o, 71);
    testing::SetLinearJudge(t, 4.f, -12.f);
    Rng rng(72);
    testing::TrainSetterOnRoom(t, net, rng, 600, 0.0, 0.6);
    Outcome out;
    const auto low = SampleSetter(t, 4000, rng, 0.25f);
    for (size_t i = 0; i < low.f.size(); ++i) out.beyond += low.goals[2 * i] > 0.65f;
    out.beyond /= 4000.0;
    for (float l : t.JudgeLogits(low.goals, {})) out.success_025 += 1.0 / (1.0 + std::exp(-l)) / 4000.0;
    const auto high = SampleSetter(t, 4000, rng, 0.75f);
    for (float l : t.JudgeLogits(high.goals, {})) out.success_075 += 1.0 / (1.0 + std::exp(-l)) / 4000.0;
    // One more step for its stats (the memory holds the room's goals by now).
    const SetterLossStats st = testing::TrainSetterOnRoom(t, net, rng, 1, 0.0, 0.6);
    EXPECT_EQ(st.support.has_value(), weight > 0.f);
    if (st.support_outside) out.outside_stat = *st.support_outside;
    fmt::print("support weight {}: beyond {:.3f} success f=0.25 {:.3f} f=0.75 {:.3f} outside {:.3f}\n", weight,
               out.beyond, out.success_025, out.success_075, out.outside_stat);
    return out;
  };
  const Outcome off = run(0.f), on = run(1.f);
  EXPECT_GT(off.beyond, 0.2);  // the group form's mixture: the case the barrier is for
  EXPECT_LT(on.beyond, 0.5 * off.beyond) << off.beyond << " " << on.beyond;
  EXPECT_NEAR(on.success_025, 0.25, 0.1);
  EXPECT_NEAR(on.success_075, 0.75, 0.1);
  EXPECT_GE(on.outside_stat, 0.0);
  EXPECT_LT(on.outside_stat, 0.25);
}

// The f = 0.25 goals, and their mean judged success, of a setter trained 600 steps with the
// support barrier (weight, outer radius) on a room the solver has mastered: J = 36 - 60 g0 is
// >= 3 for g0 <= 0.55 and <= -3 from 0.65 on, achieved goals on g0 < 0.6, every f in the group form.
struct MasteredRoomLowF {
  std::vector<float> g0;
  double success = 0;
};
MasteredRoomLowF TrainOnMasteredRoom(float weight, float outer_radius) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions o = testing::RoomOptions(FeasibilityForm::kGroup);
  o.support_weight = weight;
  o.support_outer_radius = outer_radius;
  SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), o, 73);
  testing::SetLinearJudge(t, 36.f, -60.f);
  Rng rng(74);
  testing::TrainSetterOnRoom(t, net, rng, 600, 0.0, 0.6);
  const auto low = SampleSetter(t, 4000, rng, 0.25f);
  MasteredRoomLowF out;
  for (size_t i = 0; i < low.f.size(); ++i) out.g0.push_back(low.goals[2 * i]);
  for (float l : t.JudgeLogits(low.goals, {})) out.success += 1.0 / (1.0 + std::exp(-l)) / 4000.0;
  return out;
}
double ShareIn(const std::vector<float>& g0, float from, float to) {
  double n = 0;
  for (float v : g0) n += v > from && v < to;
  return n / static_cast<double>(g0.size());
}

// Where the solver succeeds on the whole room the only goals of success 0.25 are outside it: at
// weight 1 the barrier gives way to feasibility, f = 0.25 stays calibrated, and its goals outside
// the room sit next to it. Measured after 600 steps: mean judged success at f = 0.25 0.286
// (without the barrier 0.378), its goals beyond g0 = 0.8: none (without: 0.17).
TEST(SetterRemediesTest, SupportBarrierGivesWayToFeasibilityInAMasteredRoom) {
  const MasteredRoomLowF off = TrainOnMasteredRoom(0.f, 0.f), on = TrainOnMasteredRoom(1.f, 0.f);
  const double off_far = ShareIn(off.g0, 0.8f, 2.f), on_far = ShareIn(on.g0, 0.8f, 2.f);
  fmt::print("mastered: success f=0.25 {:.3f} / {:.3f}, beyond 0.8 {:.3f} / {:.3f} (without / with the barrier)\n",
             off.success, on.success, off_far, on_far);
  EXPECT_NEAR(on.success, 0.25, 0.1) << "without the barrier " << off.success;
  EXPECT_LT(on_far, 0.5 * off_far) << off_far << " " << on_far;
}

// The band form on the same room: with support_outer_radius 0.2 the barrier rises from g0 =
// 0.65, falls from 0.746 and is 0 from 0.8 on, so the group form's low-f mixture can put its far
// part beyond the band rather than next to the wall. Measured after 600 steps, share of the
// f = 0.25 goals in the band (0.65 < g0 < 0.8) and beyond it: unbounded barrier 0.480 and 0.000,
// band 0.310 and 0.260; judged success at f = 0.25 with the band 0.377 (unbounded 0.286, no
// barrier 0.378: the group form's own calibration here).
TEST(SetterRemediesTest, SupportBandFreesGoalsFarPastTheRegion) {
  const MasteredRoomLowF unbounded = TrainOnMasteredRoom(1.f, 0.f), band = TrainOnMasteredRoom(1.f, 0.2f);
  const double unbounded_in = ShareIn(unbounded.g0, 0.65f, 0.8f), band_in = ShareIn(band.g0, 0.65f, 0.8f);
  const double unbounded_beyond = ShareIn(unbounded.g0, 0.8f, 2.f), band_beyond = ShareIn(band.g0, 0.8f, 2.f);
  fmt::print("mastered: in the band {:.3f} / {:.3f}, beyond {:.3f} / {:.3f}, success f=0.25 {:.3f} / {:.3f} "
             "(unbounded / band)\n", unbounded_in, band_in, unbounded_beyond, band_beyond, unbounded.success,
             band.success);
  EXPECT_LT(unbounded_beyond, 0.01);  // the unbounded barrier holds every goal near the region
  EXPECT_GT(band_beyond, 0.15) << "beyond the band";
  EXPECT_LT(band_in, 0.75 * unbounded_in) << unbounded_in << " " << band_in;
  EXPECT_NEAR(band.success, 0.25, 0.15);
}

// The barrier's memory is part of the trainer's state: a restored trainer's next step equals
// the original's, the barrier included.
TEST(SetterRemediesTest, SupportMemoryRoundTripsThroughTheCheckpoint) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f});
  SetterOptions o = OnlyLosses(true, true, true);
  o.support_weight = 2.f;
  o.support_memory = 40;  // smaller than what 3 batches bring: the ring has wrapped
  SetterTrainer a(net, TinyJudge(net), o, 31);
  Rng rng(32);
  for (int i = 0; i < 3; ++i) a.Step(RandomBatch(net, 32, rng));
  const auto bytes = nn::SerializeCheckpoint(a.MakeCheckpoint());
  const auto next = RandomBatch(net, 32, rng);
  const SetterStepStats sa = a.Step(next);
  SetterTrainer b(net, TinyJudge(net), o, 99);
  auto ckpt = nn::ParseCheckpoint(bytes);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  ASSERT_TRUE(b.Restore(*ckpt).ok());
  const SetterStepStats sb = b.Step(next);
  ASSERT_TRUE(sa.setter.support.has_value());
  EXPECT_EQ(sa.setter.support, sb.setter.support);
  EXPECT_EQ(sa.setter.support_outside, sb.setter.support_outside);
  EXPECT_EQ(sa.setter.total, sb.setter.total);
  // A trainer without the barrier refuses the checkpoint and names the entry it lacks.
  SetterOptions off = o;
  off.support_weight = 0.f;
  SetterTrainer d(net, TinyJudge(net), off, 31);
  const Status refused = d.Restore(*ckpt);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("the checkpoint has trainer/support_memory"), std::string::npos) << refused.message();
  // A fresh trainer (empty memory) gives another barrier on the same batch.
  SetterTrainer c(net, TinyJudge(net), o, 31);
  const SetterStepStats sc = c.Step(next);
  EXPECT_NE(sa.setter.support, sc.setter.support);
}

TEST(SetterMetricsTest, AucCalibrationAndDensityGrid) {
  EXPECT_DOUBLE_EQ(*BinaryAuc(std::vector<float>{0.1f, 0.4f, 0.35f, 0.8f}, std::vector<float>{0, 0, 1, 1}), 0.75);
  EXPECT_DOUBLE_EQ(*BinaryAuc(std::vector<float>{1, 1, 1}, std::vector<float>{0, 1, 1}), 0.5);
  EXPECT_FALSE(BinaryAuc(std::vector<float>{1, 2}, std::vector<float>{1, 1}).has_value());

  FeasibilityCalibration cal;
  cal.Add(0.1f, false);
  cal.Add(0.2f, true);
  cal.Add(0.25f, true);
  cal.Add(1.0f, true);
  EXPECT_EQ(cal.count(0), 2);
  EXPECT_DOUBLE_EQ(*cal.success_rate(0), 0.5);
  EXPECT_EQ(cal.count(1), 1);
  EXPECT_FALSE(cal.success_rate(2).has_value());
  EXPECT_DOUBLE_EQ(*cal.success_rate(3), 1.0);
  cal.Reset();
  EXPECT_EQ(cal.count(0), 0);

  // The grid's densities match LogProb and integrate to ~1 over the box.
  const auto net = TinyNet({-1.f, 0.f}, {1.f, 3.f});
  SetterTrainer t(net, TinyJudge(net), OnlyLosses(true, true, true), 61);
  Rng rng(62);
  for (int i = 0; i < 5; ++i) t.Step(RandomBatch(net, 16, rng));
  const int n = 60;
  const std::vector<float> fs = {0.25f, 0.5f, 0.75f};
  auto grid = t.DensityGrid(n, fs, nullptr);
  ASSERT_TRUE(grid.ok()) << grid.status().message();
  ASSERT_EQ(grid->size(), fs.size() * n * n);
  const double cell = (2.0 / n) * (3.0 / n);
  for (size_t k = 0; k < fs.size(); ++k) {
    double total = 0;
    for (int i = 0; i < n * n; ++i) total += (*grid)[k * n * n + static_cast<size_t>(i)] * cell;
    EXPECT_NEAR(total, 1.0, 0.05) << "f " << fs[k];
  }
  // Cell (ix = 7, iy = 40) at f = 0.5.
  const std::vector<float> g = {-1.f + 7.5f * 2.f / n, 40.5f * 3.f / n};
  const auto lp = t.LogProb(g, std::vector<float>{0.5f}, {});
  EXPECT_NEAR((*grid)[1 * n * n + 40 * n + 7], std::exp(lp[0]), 1e-4f * std::exp(lp[0]));

  const auto net3 = TinyNet({0.f, 0.f, 0.f}, {1.f, 1.f, 1.f});
  SetterTrainer t3(net3, TinyJudge(net3), OnlyLosses(true, true, true), 63);
  EXPECT_FALSE(t3.DensityGrid(10, fs, nullptr).ok());
}

TEST(SetterReplayTest, KeepsTheMostRecentAndSamplesThemUniformly) {
  SetterReplay replay(10);
  for (int i = 0; i < 25; ++i) {
    SetterExample e;
    e.goal = {static_cast<float>(i)};
    replay.Add(std::move(e));
  }
  EXPECT_EQ(replay.size(), 10);
  EXPECT_EQ(replay.total_added(), 25);
  Rng rng(3);
  std::vector<int> counts(25, 0);
  for (const SetterExample& e : replay.Sample(5000, rng)) ++counts[static_cast<size_t>(e.goal[0])];
  for (int i = 0; i < 15; ++i) EXPECT_EQ(counts[static_cast<size_t>(i)], 0) << i;
  for (int i = 15; i < 25; ++i) EXPECT_NEAR(counts[static_cast<size_t>(i)], 500, 100) << i;
}

}  // namespace
}  // namespace ssc::setter
