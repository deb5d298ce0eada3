// The Goal GAN's learner side (setter_learner/goal_gan_trainer.h, paper appendix D): the
// intermediate-difficulty rule, the labelling of goals from their attempts, the LSGAN step
// moving the generator onto the intermediate goals, and checkpoints.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "common/base/rng.h"
#include "common/models/setter_models.h"
#include "setter_learner/goal_gan_trainer.h"

namespace ssc::setter {
namespace {

TEST(GoalGanLabelTest, IntermediateIsStrictlyBetweenRminAndRmax) {
  models::GoalGanLabelOptions o{.attempts = 10, .r_min = 0.1, .r_max = 0.9};
  // 1/10 and 9/10 are the boundaries themselves: not intermediate.
  const std::vector<bool> want = {false, false, true, true, true, true, true, true, true, false, false};
  for (int s = 0; s <= 10; ++s) EXPECT_EQ(o.Intermediate(s), want[static_cast<size_t>(s)]) << s << " of 10";
  o.attempts = 3;  // the default: one or two successes of three
  EXPECT_FALSE(o.Intermediate(0));
  EXPECT_TRUE(o.Intermediate(1));
  EXPECT_TRUE(o.Intermediate(2));
  EXPECT_FALSE(o.Intermediate(3));
  o = {.attempts = 4, .r_min = 0.25, .r_max = 0.75};
  EXPECT_FALSE(o.Intermediate(1));  // 0.25 = r_min
  EXPECT_TRUE(o.Intermediate(2));
  EXPECT_FALSE(o.Intermediate(3));  // 0.75 = r_max
}

TEST(GoalLabelerTest, LabelsAGoalOnceAllItsAttemptsArrivedByActorRunAndId) {
  GoalLabeler labeler({.attempts = 3, .r_min = 0.1, .r_max = 0.9}, /*max_pending=*/100);
  const std::vector<float> g1 = {1.f, 2.f}, g2 = {3.f, 4.f};
  // Goal id 1 of actor 0 and of actor 1, interleaved: each is labelled from its own attempts.
  EXPECT_FALSE(labeler.Add(0, 7, 1, g1, true));
  EXPECT_FALSE(labeler.Add(1, 9, 1, g2, true));
  EXPECT_FALSE(labeler.Add(0, 7, 1, g1, false));
  EXPECT_FALSE(labeler.Add(1, 9, 1, g2, true));
  EXPECT_EQ(labeler.pending(), 2);
  const auto a = labeler.Add(0, 7, 1, g1, false);  // 1 of 3
  ASSERT_TRUE(a);
  EXPECT_TRUE(a->intermediate);
  EXPECT_EQ(a->goal, g1);
  const auto b = labeler.Add(1, 9, 1, g2, true);  // 3 of 3: too easy
  ASSERT_TRUE(b);
  EXPECT_FALSE(b->intermediate);
  EXPECT_EQ(b->goal, g2);
  // The same id from a restarted actor (another run) is another goal.
  EXPECT_FALSE(labeler.Add(0, 8, 1, g1, false));
  EXPECT_EQ(labeler.labelled(), 2);
  EXPECT_EQ(labeler.intermediate(), 1);
  EXPECT_EQ(labeler.pending(), 1);
}

TEST(GoalLabelerTest, DropsTheOldestPendingGoalBeyondItsBound) {
  GoalLabeler labeler({.attempts = 2}, /*max_pending=*/2);
  const std::vector<float> g = {0.f};
  EXPECT_FALSE(labeler.Add(0, 1, 1, g, true));
  EXPECT_FALSE(labeler.Add(0, 1, 2, g, true));
  EXPECT_FALSE(labeler.Add(0, 1, 3, g, true));  // drops goal 1
  EXPECT_EQ(labeler.dropped(), 1);
  EXPECT_EQ(labeler.pending(), 2);
  EXPECT_FALSE(labeler.Add(0, 1, 1, g, false));  // goal 1 starts over (drops goal 2)
  EXPECT_TRUE(labeler.Add(0, 1, 3, g, false));
  EXPECT_EQ(labeler.dropped(), 2);
}

// Location finding's goal box (16 x 16).
models::GoalGanConfig Box16() {
  models::GoalGanConfig c;
  c.goal_dim = 2;
  c.low = {0.f, 0.f};
  c.high = {16.f, 16.f};
  return c;
}

// The intermediate region of the synthetic set: a square of 9% of the box.
bool InRegion(float x, float y) { return x > 9.6f && x < 14.4f && y > 1.6f && y < 6.4f; }

double FractionInRegion(const std::vector<float>& goals) {
  int in = 0;
  for (size_t i = 0; i + 1 < goals.size(); i += 2) in += InRegion(goals[i], goals[i + 1]) ? 1 : 0;
  return static_cast<double>(in) / static_cast<double>(goals.size() / 2);
}

TEST(GoalGanTrainerTest, GeneratorMovesItsMassOntoTheIntermediateGoals) {
  // Goals uniform over the box, labelled intermediate inside the region: the discriminator
  // learns where the labelled-1 goals are, and the generator moves there (Florensa et al.
  // section 4.2). Default nets, step, LSGAN constants and uniform pretraining.
  GoalGanTrainer trainer(Box16(), GoalGanOptions{}, /*seed=*/3);
  trainer.PretrainUniform(trainer.options().pretrain_steps);
  const double before = FractionInRegion(trainer.Sample(4000));
  Rng rng(5);
  std::vector<LabelledGoal> data;
  for (int i = 0; i < 2000; ++i) {
    const float x = 16.f * rng.UniformF(), y = 16.f * rng.UniformF();
    data.push_back({{x, y}, InRegion(x, y)});
  }
  std::vector<LabelledGoal> batch;
  for (int step = 0; step < 600; ++step) {
    batch.clear();
    for (int i = 0; i < trainer.options().batch_size; ++i) batch.push_back(data[rng.UniformInt(data.size())]);
    const NamedScalars st = trainer.Step(batch);
    ASSERT_TRUE(std::isfinite(*st.Find("gan.d_loss")) && std::isfinite(*st.Find("gan.g_loss"))) << step;
  }
  EXPECT_EQ(trainer.steps(), 600);  // pretraining steps are not counted
  const double after = FractionInRegion(trainer.Sample(4000));
  std::printf("generated goals in the intermediate region (9%% of the box): %.3f before, %.3f after\n", before, after);
  // Measured at this seed: 0.00 after the pretraining, 0.99 after these 600 steps.
  EXPECT_LT(before, 0.3);
  EXPECT_GT(after, 0.5);  // well above the region's area
  // The discriminator scores the region above the rest of the box.
  const std::vector<float> scores = trainer.Scores(std::vector<float>{12.f, 4.f, 3.f, 13.f});
  EXPECT_GT(scores[0], scores[1]);
}

TEST(GoalGanTrainerTest, ARestoredTrainerStepsAsTheOriginal) {
  GoalGanOptions o;
  o.batch_size = 8;
  GoalGanTrainer a(Box16(), o, 1), b(Box16(), o, 2);
  std::vector<LabelledGoal> batch;
  for (int i = 0; i < 8; ++i) batch.push_back({{1.5f * static_cast<float>(i), 8.f}, i % 2 == 0});
  for (int i = 0; i < 3; ++i) (void)a.Step(batch);
  ASSERT_TRUE(b.Restore(a.MakeCheckpoint()).ok());
  EXPECT_EQ(b.steps(), 3);
  (void)a.Step(batch);
  (void)b.Step(batch);
  const auto pa = a.PublishBlob(), pb = b.PublishBlob();
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) ASSERT_EQ(pa[i], pb[i]) << i;
  EXPECT_EQ(a.Sample(4), b.Sample(4));
  // Another net size is refused, and leaves the trainer as it was.
  models::GoalGanConfig wider = Box16();
  wider.generator_hidden = {32};
  GoalGanTrainer c(wider, o, 1);
  EXPECT_FALSE(c.Restore(a.MakeCheckpoint()).ok());
  EXPECT_EQ(c.steps(), 0);
}

}  // namespace
}  // namespace ssc::setter
