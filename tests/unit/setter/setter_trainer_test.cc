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
#include "setter_learner/terms/term.h"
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

double Get(const NamedScalars& s, std::string_view name) {
  const std::optional<double> v = s.Find(name);
  SSC_CHECK_MSG(v.has_value(), "no stat " + std::string(name));
  return *v;
}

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
  // Every term is registered; the paper's three losses are on, the rest off.
  EXPECT_EQ(SetterTermNames(), (std::vector<std::string>{"coverage", "desirability", "entropy_floor", "feasibility",
                                                          "support", "validity"}));
  EXPECT_TRUE(o->term<ValidityOptions>().on && o->term<FeasibilityOptions>().on && o->term<CoverageOptions>().on);
  EXPECT_FALSE(o->term<DesirabilityOptions>().on);
  EXPECT_FLOAT_EQ(o->term<DesirabilityOptions>().critic_clip, 0.1f);
  EXPECT_FALSE(o->term<EntropyFloorOptions>().on);
  EXPECT_EQ(o->term<FeasibilityOptions>().form, FeasibilityForm::kGoal);
  EXPECT_FALSE(o->term<SupportOptions>().on);  // the support barrier is off
  EXPECT_FLOAT_EQ(o->term<SupportOptions>().radius, 0.05f);
  EXPECT_EQ(o->term<SupportOptions>().memory, 4096);
  EXPECT_FLOAT_EQ(o->term<ValidityOptions>().noise, 0.02f);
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

  for (auto [key, value] : {std::pair{"setter.conditioning", "pixels"}, {"setter.validity_weight", "-1"},
                            {"setter.edge_margin", "0"}, {"judge.logit_bound", "-2"},
                            {"setter.feasibility_form", "group"}, {"setter.feasibility_group", "0"},
                            {"setter.feasibility_blend_to", "1.5"}, {"setter.support_weight", "-1"},
                            {"setter.support_radius", "0"}, {"setter.support_memory", "0"}}) {
    Config bad;  // the schema refuses the value when it is set, naming the key
    const Status st = bad.Set(key, value);
    ASSERT_FALSE(st.ok()) << key;
    EXPECT_NE(st.message().find(key), std::string::npos) << st.message();
  }
  // Values each in range alone that are refused together, naming the key at fault: the
  // blend's bounds must rise.
  {
    Config bad;
    ASSERT_TRUE(bad.Set("setter.feasibility_blend_from", "0.8").ok());
    ASSERT_TRUE(bad.Set("setter.feasibility_blend_to", "0.7").ok());
    const auto b = SetterOptions::FromConfig(bad);
    ASSERT_FALSE(b.ok());
    EXPECT_NE(b.status().message().find("setter.feasibility_blend_from"), std::string::npos) << b.status().message();
  }
  for (const auto& [key, name] : {std::pair{"setter.entropy_floor_weight", "entropy_floor"}, {"setter.support_weight", "support"}}) {
    Config on;  // a remedy term's weight > 0 switches it on
    ASSERT_TRUE(on.Set(key, "2").ok());
    const auto t = SetterOptions::FromConfig(on);
    ASSERT_TRUE(t.ok()) << t.status().message();
    EXPECT_TRUE(t->terms.At(name).on) << name;
    EXPECT_FLOAT_EQ(t->terms.At(name).weight, 2.f);
  }
  Config resize;
  ASSERT_TRUE(resize.Set("setter.conditioning", "resize4").ok());
  auto r = SetterTrainer::Create(resize, spec, 1);  // no conditioning size in the spec
  ASSERT_FALSE(r.ok());
  {  // the support barrier runs conditioned (its memory carries each goal's episode)
    Config support;
    ASSERT_TRUE(support.Set("setter.conditioning", "resize4").ok());
    ASSERT_TRUE(support.Set("setter.support_weight", "1").ok());
    models::SetterEnvSpec cspec = spec;
    cspec.conditioning_size = 6;
    auto s = SetterTrainer::Create(support, cspec, 1);
    ASSERT_TRUE(s.ok()) << s.status().message();
    EXPECT_EQ((*s)->term_names(), (std::vector<std::string>{"coverage", "feasibility", "support", "validity"}));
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
// and the RNG are covered (resnet conditioning, desirability, the blend's state on).
TEST(SetterTrainerTest, CheckpointRoundTripGivesIdenticalNextStep) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f}, SetterConditioningKind::kResnet);
  SetterOptions o = OnlyLosses(true, true, true, true);
  o.term<FeasibilityOptions>().form = FeasibilityForm::kBlend;
  SetterTrainer a(net, TinyJudge(net), o, 21);
  Rng rng(22);
  for (int i = 0; i < 3; ++i) a.Step(RandomBatch(net, 16, rng, true));
  const auto bytes = nn::SerializeCheckpoint(a.MakeCheckpoint());
  const auto next = RandomBatch(net, 16, rng, true);
  const StepStats sa = a.Step(next);

  SetterTrainer b(net, TinyJudge(net), o, 99);
  auto ckpt = nn::ParseCheckpoint(bytes);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  ASSERT_TRUE(b.Restore(*ckpt).ok());
  EXPECT_EQ(b.steps(), 3);
  const StepStats sb = b.Step(next);
  EXPECT_EQ(sa.step, sb.step);
  ASSERT_EQ(sa.scalars.values().size(), sb.scalars.values().size());
  for (size_t i = 0; i < sa.scalars.values().size(); ++i) {
    EXPECT_EQ(sa.scalars.values()[i].name, sb.scalars.values()[i].name);
    EXPECT_EQ(sa.scalars.values()[i].value, sb.scalars.values()[i].value) << sa.scalars.values()[i].name;
  }
  for (const char* name : {"judge.loss", "wasserstein", "setter_loss.total", "setter_loss.validity",
                           "setter_loss.feasibility", "feasibility_blend"})
    EXPECT_TRUE(sa.scalars.Has(name)) << name;
  const auto ca = a.MakeCheckpoint(), cb = b.MakeCheckpoint();
  EXPECT_EQ(ca.params, cb.params);
  EXPECT_EQ(ca.optimizer_slots, cb.optimizer_slots);
  EXPECT_EQ(ca.counters, cb.counters);

  // A trainer of another layout, or of the same layout under another edge margin (another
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
  auto other_margin = net;
  other_margin.flow.edge_margin = 0.02f;
  expect_refused(other_margin, "written with setter.edge_margin=0.00999999978, this config has setter.edge_margin=0.0199999996");
  // A checkpoint from before the constants were recorded still restores.
  auto legacy = *ckpt;
  legacy.metadata = "setter";
  SetterTrainer e(net, TinyJudge(net), o, 6);
  EXPECT_TRUE(e.Restore(legacy).ok());
  EXPECT_EQ(e.steps(), 3);

  // A checkpoint of the earlier layout, with one Adam per loss over the shared ResNet, is
  // refused by name (not by a crash or a bare hash mismatch) and changes nothing.
  auto two = *ckpt;
  const int64_t cond_steps = two.counters.at("adam_steps/conditioning");
  two.counters.erase("adam_steps/conditioning");
  two.counters["adam_steps/judge_conditioning"] = cond_steps;
  two.counters["adam_steps/setter_conditioning"] = cond_steps;
  const size_t cond_slots = 2 * static_cast<size_t>(a.conditioning_store().num_floats());
  two.optimizer_slots.insert(two.optimizer_slots.end(), cond_slots, 0.f);
  SetterTrainer old(net, TinyJudge(net), o, 7);
  const auto before_old = old.MakeCheckpoint();
  const Status refused = old.Restore(two);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("two optimizers for the conditioning ResNet"), std::string::npos) << refused.message();
  EXPECT_EQ(old.MakeCheckpoint().params, before_old.params);
  EXPECT_EQ(old.steps(), 0);
  // So is one holding the removed loss normalisation's running magnitudes.
  auto magnitudes = *ckpt;
  nn::ParamEntry entry;
  entry.name = "trainer/loss_magnitude";
  entry.shape = nn::Shape{4};
  magnitudes.layout.push_back(entry);
  const Status refused_magnitudes = old.Restore(magnitudes);
  EXPECT_FALSE(refused_magnitudes.ok());
  EXPECT_NE(refused_magnitudes.message().find("trainer/loss_magnitude"), std::string::npos) << refused_magnitudes.message();
}

// What the setter learner publishes its parameters under, and what an actor's subscriber
// expects: the flow's fixed constants and the goal box, which the layout hash does not see. The
// checkpoint's metadata keeps its format (checkpoints written before still restore).
TEST(SetterTrainerTest, PublishedModelNameCarriesTheConstantsAndTheGoalBox) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f});
  EXPECT_EQ(net.ParamsModel(),
            "setter setter.edge_margin=0.00999999978 setter.feature_scale=0.100000001 goal_box=0:2,-1:1");
  auto other = net;
  other.flow.edge_margin = 0.02f;
  EXPECT_NE(other.ParamsModel(), net.ParamsModel());
  other = net;
  other.flow.high[1] = 2.f;
  EXPECT_NE(other.ParamsModel(), net.ParamsModel());

  SetterTrainer t(net, TinyJudge(net), OnlyLosses(true, true, true), 1);
  EXPECT_EQ(t.MakeCheckpoint().metadata,
            "setter setter.edge_margin=0.00999999978 setter.feature_scale=0.100000001 "
            "judge.feature_scale=" + fmt::format("{:.9g}", static_cast<double>(TinyJudge(net).feature_scale)));
}

// The group form (the blend at a = 1) on a conditioned setter (each group takes its first row's episode) with
// batches that are a multiple of the group, ragged (13 = 3 groups of 4 + 1 row on its own)
// and smaller than one group: every loss is finite and the parameters move.
TEST(SetterTrainerTest, GroupFeasibilityHandlesConditioningAndRaggedBatches) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f}, SetterConditioningKind::kResize4);
  SetterOptions o = OnlyLosses(true, true, true);
  testing::FullBlend(o.term<FeasibilityOptions>());
  o.term<FeasibilityOptions>().group = 4;
  SetterTrainer t(net, TinyJudge(net), o, 23);
  Rng rng(24);
  for (int n : {16, 13, 3, 1}) {
    const auto values = [&] { return std::vector<float>(t.setter_store().values().begin(), t.setter_store().values().end()); };
    const std::vector<float> before = values();
    const StepStats st = t.Step(RandomBatch(net, n, rng, false));
    EXPECT_EQ(Get(st.scalars, "feasibility_blend"), 1.0) << n;
    const double feasibility = Get(st.scalars, "setter_loss.feasibility");
    EXPECT_TRUE(std::isfinite(feasibility)) << n;
    EXPECT_GE(feasibility, 0.0) << n;
    EXPECT_TRUE(std::isfinite(Get(st.scalars, "setter_loss.total"))) << n;
    EXPECT_NE(values(), before) << n;
  }
}

// The blend form is exactly the paper's per-goal form while the judge says the solver rarely
// reaches its achieved goals on demand (mean sigmoid J below blend_from), exactly the group
// form once it says it always does (above blend_to; the reference is the blend held at a = 1),
// and in between weighs the group form by the linear ramp it reports. Same seed, same
// batches: the parameters after 3 steps are equal.
TEST(SetterTrainerTest, BlendFeasibilityIsTheGoalFormBeforeMasteryAndTheGroupFormAfter) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  enum Kind { kBlend, kGoal, kGroup };
  auto make = [&](Kind kind, float judge_bias) {
    SetterOptions o = OnlyLosses(true, true, true);
    FeasibilityOptions& fo = o.term<FeasibilityOptions>();
    fo.form = kind == kGoal ? FeasibilityForm::kGoal : FeasibilityForm::kBlend;
    fo.group = 4;
    fo.blend_from = 0.3f;
    fo.blend_to = 0.7f;
    if (kind == kGroup) testing::FullBlend(fo);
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
  for (const auto& [bias, reference] : {std::pair{-3.f, kGoal}, std::pair{3.f, kGroup}}) {
    SCOPED_TRACE(bias);
    auto blend = make(kBlend, bias), ref = make(reference, bias);
    Rng r1(72), r2(72);
    for (int step = 0; step < 3; ++step) {
      const NamedScalars sb = blend->TrainSetter(batch(r1)), sr = ref->TrainSetter(batch(r2));
      EXPECT_NEAR(Get(sb, "achieved_feasibility"), 1.0 / (1.0 + std::exp(-bias)), 1e-5);
      EXPECT_EQ(Get(sb, "feasibility_blend"), bias < 0.f ? 0.0 : 1.0);
      EXPECT_EQ(sr.Has("feasibility_blend"), reference == kGroup);
      EXPECT_EQ(Get(sb, "setter_loss.feasibility"), Get(sr, "setter_loss.feasibility"));
    }
    EXPECT_EQ(params(*blend), params(*ref));
  }
  // A batch without achieved goals keeps the last weight, across a checkpoint too.
  {
    auto t = make(kBlend, 3.f);
    Rng r(74);
    ASSERT_EQ(Get(t->TrainSetter(batch(r)), "feasibility_blend"), 1.0);
    auto restored = make(kBlend, 3.f);
    ASSERT_TRUE(restored->Restore(t->MakeCheckpoint()).ok());
    std::vector<SetterExample> none = batch(r);
    for (SetterExample& e : none) e.has_achieved_goal = false;
    const NamedScalars sn = restored->TrainSetter(none);
    EXPECT_FALSE(sn.Has("achieved_feasibility"));
    EXPECT_EQ(Get(sn, "feasibility_blend"), 1.0);
  }
  // sigmoid(0) = 0.5: half-way up the ramp from 0.3 to 0.7.
  auto mid = make(kBlend, 0.f);
  Rng r3(73);
  const NamedScalars sm = mid->TrainSetter(batch(r3));
  EXPECT_NEAR(Get(sm, "feasibility_blend"), 0.5, 1e-5);
  EXPECT_TRUE(std::isfinite(Get(sm, "setter_loss.feasibility")));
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
// only pushes them. Measured after 300 all-success steps: unbounded mean logit 10.3, bounded
// (b = 3) 2.99.
TEST(SetterRemediesTest, BoundedLogitsLimitASaturatedJudge) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  auto train = [&](float bound) {
    auto judge = TinyJudge(net);
    judge.logit_bound = bound;
    SetterTrainer t(net, judge, OnlyLosses(false, false, true), 41);
    Rng rng(42);
    for (int step = 0; step < 300; ++step) {
      std::vector<SetterExample> batch;
      for (int i = 0; i < 64; ++i) batch.push_back(MakeExample(net, testing::UniformGoal(net, rng), true, rng));
      t.TrainJudge(batch);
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
  const auto plain = train(0.f), bounded = train(3.f);
  EXPECT_GT(mean(plain), 5.0);
  for (float v : bounded) EXPECT_LE(std::abs(v), 3.f);
  EXPECT_GT(mean(bounded), 2.5);
}

// The entropy floor against the collapse after mastery: a saturated synthetic judge
// J(g) = 6 - 12 |g0 - 0.5| (+6 inside, 0 on the g0 edges). The paper's feasibility +
// coverage fold the setter's mass onto the edges (entropy far below the uniform 0 nats); the
// entropy floor keeps it near uniform. Measured after 300 steps: paper -1.85, floor (gap 0.5,
// weight 100) -0.61.
TEST(SetterRemediesTest, EntropyFloorPreventsCollapseOnASaturatedJudge) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  auto run = [&](float floor_weight) {
    SetterOptions o = OnlyLosses(false, true, true);
    o.term<EntropyFloorOptions>().on = floor_weight > 0.f;
    o.term<EntropyFloorOptions>().weight = floor_weight;
    o.term<EntropyFloorOptions>().gap = 0.5f;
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
  const double paper = run(0.f);
  const double floored = run(100.f);
  EXPECT_LT(paper, -1.0);
  EXPECT_GT(floored, -0.5 - 0.2) << "paper " << paper;
}

// Remedy (d), the group form of the feasibility loss (the blend at a = 1), on a mastered "room": a fixed judge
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
  auto run = [&](bool group) {
    SetterTrainer t(net, TinyJudge(net, /*hidden=*/4, /*layers=*/1), testing::RoomOptions(group), 61);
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
  const Outcome paper = run(false), group = run(true);
  EXPECT_NEAR(group.mean_success[0], 0.25, 0.1);
  EXPECT_NEAR(group.mean_success[1], 0.5, 0.1);
  EXPECT_NEAR(group.mean_success[2], 0.75, 0.1);
  EXPECT_GE(group.covered, 90);
  EXPECT_LT(paper.covered, 50);
}

// The support barrier on a room the solver is still learning (achieved goals uniform on g0 < 0.6, J =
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
    SetterOptions o = testing::RoomOptions(/*group=*/true);
    o.term<SupportOptions>().on = weight > 0.f;
    o.term<SupportOptions>().weight = weight;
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
    const NamedScalars st = testing::TrainSetterOnRoom(t, net, rng, 1, 0.0, 0.6);
    EXPECT_EQ(st.Has("setter_loss.support"), weight > 0.f);
    if (const auto v = st.Find("support_outside")) out.outside_stat = *v;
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
// support barrier (weight) on a room the solver has mastered: J = 36 - 60 g0 is
// >= 3 for g0 <= 0.55 and <= -3 from 0.65 on, achieved goals on g0 < 0.6, every f in the group form.
struct MasteredRoomLowF {
  std::vector<float> g0;
  double success = 0;
};
MasteredRoomLowF TrainOnMasteredRoom(float weight) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f});
  SetterOptions o = testing::RoomOptions(/*group=*/true);
  o.term<SupportOptions>().on = weight > 0.f;
  o.term<SupportOptions>().weight = weight;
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
  const MasteredRoomLowF off = TrainOnMasteredRoom(0.f), on = TrainOnMasteredRoom(1.f);
  const double off_far = ShareIn(off.g0, 0.8f, 2.f), on_far = ShareIn(on.g0, 0.8f, 2.f);
  fmt::print("mastered: success f=0.25 {:.3f} / {:.3f}, beyond 0.8 {:.3f} / {:.3f} (without / with the barrier)\n",
             off.success, on.success, off_far, on_far);
  EXPECT_NEAR(on.success, 0.25, 0.1) << "without the barrier " << off.success;
  EXPECT_LT(on_far, 0.5 * off_far) << off_far << " " << on_far;
}

// The barrier's memory is part of the trainer's state: a restored trainer's next step equals
// the original's, the barrier included.
TEST(SetterRemediesTest, SupportMemoryRoundTripsThroughTheCheckpoint) {
  const auto net = TinyNet({0.f, -1.f}, {2.f, 1.f});
  SetterOptions o = OnlyLosses(true, true, true);
  o.term<SupportOptions>().on = true;
  o.term<SupportOptions>().weight = 2.f;
  o.term<SupportOptions>().memory = 40;  // smaller than what 3 batches bring: the ring has wrapped
  SetterTrainer a(net, TinyJudge(net), o, 31);
  Rng rng(32);
  for (int i = 0; i < 3; ++i) a.Step(RandomBatch(net, 32, rng));
  const auto bytes = nn::SerializeCheckpoint(a.MakeCheckpoint());
  const auto next = RandomBatch(net, 32, rng);
  const StepStats sa = a.Step(next);
  SetterTrainer b(net, TinyJudge(net), o, 99);
  auto ckpt = nn::ParseCheckpoint(bytes);
  ASSERT_TRUE(ckpt.ok()) << ckpt.status().message();
  ASSERT_TRUE(b.Restore(*ckpt).ok());
  const StepStats sb = b.Step(next);
  ASSERT_TRUE(sa.scalars.Has("setter_loss.support"));
  EXPECT_EQ(sa.scalars.Find("setter_loss.support"), sb.scalars.Find("setter_loss.support"));
  EXPECT_EQ(sa.scalars.Find("support_outside"), sb.scalars.Find("support_outside"));
  EXPECT_EQ(sa.scalars.Find("setter_loss.total"), sb.scalars.Find("setter_loss.total"));
  // A trainer without the barrier refuses the checkpoint and names the entry it lacks.
  SetterOptions off = o;
  off.term<SupportOptions>().on = false;
  SetterTrainer d(net, TinyJudge(net), off, 31);
  const Status refused = d.Restore(*ckpt);
  EXPECT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("the checkpoint has trainer/support_memory"), std::string::npos) << refused.message();
  // A fresh trainer (empty memory) gives another barrier on the same batch.
  SetterTrainer c(net, TinyJudge(net), o, 31);
  const StepStats sc = c.Step(next);
  EXPECT_NE(sa.scalars.Find("setter_loss.support"), sc.scalars.Find("setter_loss.support"));
}

// The support barrier on a conditioned setter (resize4): two kinds of episode, A (conditioning
// all 0) whose achieved goals are uniform on g0 in [0, 0.3] and B (all 1) on g0 in [0.7, 1],
// half of every batch each, coverage pulling each episode's goals over the whole box. The
// barrier's memory carries each goal's episode, so it pulls A's goals into A's region and B's
// into B's, not into the union of both. Measured after 400 steps, share of A's goals with
// g0 < 0.35 and of B's with g0 > 0.65: 0.97 and 0.93 with the barrier (in the other's region:
// 0.000 and 0.001), 0.37 and 0.41 without.
TEST(SetterRemediesTest, ConditionedSupportBarrierPullsEachEpisodeToItsOwnRegion) {
  auto net = TinyNet({0.f, 0.f}, {1.f, 1.f}, SetterConditioningKind::kResize4);
  net.flow.feature_scale = 1.f;  // episodes 0 and 1 apart, as the flow sees them
  const auto episode = [&](bool b) {
    SetterExample e;
    e.goal = {0.5f, 0.5f};
    e.conditioning.assign(static_cast<size_t>(net.conditioning_size), b ? 1.f : 0.f);
    return e;
  };
  struct Share {
    double a_own = 0, a_other = 0, b_own = 0, b_other = 0, outside = -1;
  };
  auto run = [&](bool barrier) {
    SetterOptions o = OnlyLosses(false, false, true);
    o.term<SupportOptions>().on = barrier;
    o.term<SupportOptions>().weight = 1.f;
    o.term<SupportOptions>().memory = 512;
    SetterTrainer t(net, TinyJudge(net), o, 91);
    Rng rng(92);
    NamedScalars last;
    for (int step = 0; step < 400; ++step) {
      std::vector<SetterExample> batch;
      for (int i = 0; i < 64; ++i) {
        const bool b = i % 2 == 1;
        SetterExample e = episode(b);
        e.has_achieved_goal = true;
        e.achieved_goal = {static_cast<float>(b ? rng.Uniform(0.7, 1.0) : rng.Uniform(0.0, 0.3)), rng.UniformF()};
        batch.push_back(std::move(e));
      }
      last = t.TrainSetter(batch);
    }
    Share s;
    if (const auto v = last.Find("support_outside")) s.outside = *v;
    const int n = 2000;
    for (bool b : {false, true}) {
      const std::vector<SetterExample> rows(n, episode(b));
      std::vector<float> z(2 * n), f(n);
      for (float& v : z) v = static_cast<float>(rng.Normal());
      for (float& v : f) v = static_cast<float>(rng.Uniform(0.01, 0.99));
      const auto goals = t.Generate(z, f, rows);
      double low = 0, high = 0;
      for (int i = 0; i < n; ++i) {
        low += goals[2 * static_cast<size_t>(i)] < 0.35f;
        high += goals[2 * static_cast<size_t>(i)] > 0.65f;
      }
      (b ? s.b_own : s.a_own) = (b ? high : low) / n;
      (b ? s.b_other : s.a_other) = (b ? low : high) / n;
    }
    fmt::print("conditioned support {}: A own {:.3f} other {:.3f}, B own {:.3f} other {:.3f}, outside {:.3f}\n",
               barrier, s.a_own, s.a_other, s.b_own, s.b_other, s.outside);
    return s;
  };
  const Share off = run(false), on = run(true);
  EXPECT_GT(on.a_own, 0.8);
  EXPECT_GT(on.b_own, 0.8);
  EXPECT_LT(on.a_other, 0.1);
  EXPECT_LT(on.b_other, 0.1);
  EXPECT_LT(off.a_own, 0.6);  // coverage alone spreads both over the box
  EXPECT_LT(off.b_own, 0.6);
  EXPECT_GE(on.outside, 0.0);
  EXPECT_LT(on.outside, 0.3);
}

// One Adam steps the shared conditioning ResNet on the sum of the judge's and the setter's
// gradients, so the judge's fixed down-weighting (judge.feature_scale, 1e-5 here) limits its
// pull: a Step moves the ResNet as the setter's loss alone does, to within a small fraction.
// The judge's loss stepped alone through Adam, which renormalises its gradient, moves it a
// large fraction of the setter's step: what a second optimizer for the judge's share added
// each step. Measured on the first step: |step - setter alone| / |setter alone| 8.7e-3,
// |judge alone| / |setter alone| 0.26 (at judge.feature_scale 1e-2: 0.32 and 0.96; at 1e-6,
// 8e-4 and 0.05, where Adam's epsilon 1e-8 meets the judge's gradient).
TEST(SetterTrainerTest, OneOptimizerStepsTheSharedResNetOnBothLosses) {
  const auto net = TinyNet({0.f, 0.f}, {1.f, 1.f}, SetterConditioningKind::kResnet);
  auto judge = TinyJudge(net);
  judge.feature_scale = 1e-5f;
  // Validity and coverage: the setter's gradient does not depend on the judge's own update.
  const SetterOptions o = OnlyLosses(true, false, true);
  Rng rng(95);
  const auto batch = RandomBatch(net, 32, rng);
  const auto resnet_step = [&](int which) {  // 0: Step, 1: TrainSetter, 2: TrainJudge
    SetterTrainer t(net, judge, o, 96);
    const std::vector<float> before(t.conditioning_store().values().begin(), t.conditioning_store().values().end());
    if (which == 0) t.Step(batch);
    if (which == 1) t.TrainSetter(batch);
    if (which == 2) t.TrainJudge(batch);
    std::vector<double> delta(before.size());
    for (size_t i = 0; i < before.size(); ++i) delta[i] = t.conditioning_store().values()[i] - before[i];
    return delta;
  };
  const auto norm = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s);
  };
  const auto both = resnet_step(0), setter = resnet_step(1), judge_alone = resnet_step(2);
  std::vector<double> diff(both.size());
  for (size_t i = 0; i < both.size(); ++i) diff[i] = both[i] - setter[i];
  const double mix = norm(diff) / norm(setter), judge_share = norm(judge_alone) / norm(setter);
  fmt::print("resnet step: |step - setter| / |setter| {:.2e}, |judge| / |setter| {:.3f}\n", mix, judge_share);
  ASSERT_GT(norm(setter), 0.0);
  EXPECT_LT(mix, 0.05);
  EXPECT_GT(judge_share, 0.15);
  // The checkpoint has one optimizer group for it.
  SetterTrainer t(net, judge, o, 96);
  const auto ckpt = t.MakeCheckpoint();
  EXPECT_TRUE(ckpt.counters.contains("adam_steps/conditioning"));
  EXPECT_FALSE(ckpt.counters.contains("adam_steps/judge_conditioning"));
  EXPECT_FALSE(ckpt.counters.contains("adam_steps/setter_conditioning"));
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
  SetterReplay replay(10, BatchShape{/*goal_dim=*/1});
  for (int i = 0; i < 25; ++i) {
    SetterExample e;
    e.goal = {static_cast<float>(i)};
    replay.Add(e);
  }
  EXPECT_EQ(replay.size(), 10);
  EXPECT_EQ(replay.total_added(), 25);
  Rng rng(3);
  std::vector<int> counts(25, 0);
  const SetterBatch& b = replay.Sample(5000, rng);
  ASSERT_EQ(b.n, 5000);
  for (float g : b.goals) ++counts[static_cast<size_t>(g)];
  for (int i = 0; i < 15; ++i) EXPECT_EQ(counts[static_cast<size_t>(i)], 0) << i;
  for (int i = 15; i < 25; ++i) EXPECT_NEAR(counts[static_cast<size_t>(i)], 500, 100) << i;
}

// Every column of a sampled row is that example's: the same batch as PackBatch of the
// examples drawn, rows without an achieved goal left out of the achieved column.
TEST(SetterReplayTest, SampledRowsCarryEveryColumnOfTheirExample) {
  const BatchShape shape{/*goal_dim=*/2, /*conditioning_size=*/3, /*observation_size=*/4, /*desired=*/true};
  SetterReplay replay(5, shape);
  std::vector<SetterExample> added;
  for (int i = 0; i < 8; ++i) {  // wraps: the last 5 remain
    SetterExample e;
    const float v = static_cast<float>(i);
    e.goal = {v, v + 0.5f};
    e.feasibility = 0.1f * v;
    e.success = i % 2 == 0;
    e.has_achieved_goal = i % 3 != 0;
    if (e.has_achieved_goal) e.achieved_goal = {v + 0.25f, v + 0.75f};
    e.conditioning = {v, 2 * v, 3 * v};
    e.first_observation = {static_cast<uint8_t>(i), 1, 2, 3};
    e.desired_goal = {-v, -v};
    replay.Add(e);
    added.push_back(e);
  }
  Rng rng(4);
  const SetterBatch& b = replay.Sample(40, rng);
  std::vector<SetterExample> drawn;
  for (int64_t i = 0; i < b.n; ++i) {
    const int k = static_cast<int>(b.goals[static_cast<size_t>(2 * i)]);
    ASSERT_GE(k, 3);
    drawn.push_back(added[static_cast<size_t>(k)]);
  }
  SetterBatch expected;
  PackBatch(drawn, shape, expected);
  EXPECT_EQ(b.goals, expected.goals);
  EXPECT_EQ(b.labels, expected.labels);
  EXPECT_EQ(b.feasibility, expected.feasibility);
  EXPECT_EQ(b.achieved_rows, expected.achieved_rows);
  EXPECT_EQ(b.achieved, expected.achieved);
  EXPECT_EQ(b.conditioning, expected.conditioning);
  EXPECT_EQ(b.observations, expected.observations);
  EXPECT_EQ(b.desired, expected.desired);
  EXPECT_LT(b.achieved_rows.size(), 40u);
}

}  // namespace
}  // namespace ssc::setter
