// SolverTrainer without transport: a checkpoint restores parameters, optimizer state and
// counters exactly (the next update of a restored trainer equals the original's), and
// repeated updates on one batch fit its value targets.
#include "solver_learner/trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "common/base/rng.h"
#include "solver_learner/batch.h"
#include "solver_learner/learner.h"

namespace ssc::solver {
namespace {

models::SolverNetConfig TinyNet() {
  models::SolverNetConfig c = models::SolverNetConfig::Paper(/*height=*/6, /*width=*/6, /*channels_in=*/3,
                                                             /*num_actions=*/4, /*goal_dim=*/2);
  c.goal_low = {0.f, 0.f};
  c.goal_high = {16.f, 16.f};
  c.channels = {2, 2};
  c.blocks = 1;
  c.torso = 8;
  c.goal_embed = 4;
  c.lstm = 8;
  c.policy_hidden = 6;
  c.value_hidden = 6;
  return c;
}

TrainerOptions Options() {
  TrainerOptions o;
  o.rmsprop.learning_rate = 1e-3f;
  o.rmsprop.epsilon = 1e-5f;
  return o;
}

// Random frames and goals in [0, 16], an episode end with reward 1 in column 0.
TrajectoryBatch RandomBatch(const models::SolverNetConfig& c, int t, int b, uint64_t seed) {
  Rng rng(seed);
  TrajectoryBatch batch(BatchShape{{.unroll_length = t, .height = c.height, .width = c.width, .channels = c.channels_in,
                                    .num_actions = c.num_actions, .goal_dim = c.goal_dim, .state_size = 2 * c.lstm},
                                   b});
  for (uint8_t& p : batch.observations) p = static_cast<uint8_t>(rng.UniformInt(256));
  for (float& g : batch.goals) g = static_cast<float>(rng.Uniform(0.0, 16.0));
  for (int j = 0; j < b; ++j) batch.episode_start[static_cast<size_t>(j)] = 1;
  for (size_t i = 0; i < batch.actions.size(); ++i) {
    batch.actions[i] = static_cast<int32_t>(rng.UniformInt(static_cast<uint64_t>(c.num_actions)));
    batch.discounts[i] = 1.f;
  }
  batch.rewards[static_cast<size_t>(t / 2) * b] = 1.f;
  batch.discounts[static_cast<size_t>(t / 2) * b] = 0.f;
  batch.episode_start[static_cast<size_t>(t / 2 + 1) * b] = 1;
  return batch;
}

TEST(SolverTrainerTest, RestoredTrainerContinuesIdentically) {
  const models::SolverNetConfig c = TinyNet();
  SolverTrainer a(c, Options(), /*seed=*/1);
  const TrajectoryBatch batch = RandomBatch(c, 5, 3, 7);
  for (int i = 0; i < 3; ++i) a.Update(batch);
  const nn::Checkpoint ckpt = a.MakeCheckpoint();
  SolverTrainer b(c, Options(), /*seed=*/2);  // other initial parameters, overwritten by Restore
  ASSERT_TRUE(b.Restore(ckpt).ok());
  EXPECT_EQ(b.updates(), 3);
  EXPECT_EQ(b.frames(), 3 * 5 * 3);
  const TrajectoryBatch next = RandomBatch(c, 5, 3, 8);
  a.Update(next);
  b.Update(next);
  const auto va = a.store().values(), vb = b.store().values();
  ASSERT_EQ(va.size(), vb.size());
  for (size_t i = 0; i < va.size(); ++i) ASSERT_EQ(va[i], vb[i]) << "parameter " << i;
}

TEST(SolverTrainerTest, UpdatesFitTheValuesOfAFixedBatch) {
  const models::SolverNetConfig c = TinyNet();
  SolverTrainer trainer(c, Options(), /*seed=*/3);
  const TrajectoryBatch batch = RandomBatch(c, 6, 4, 11);
  const float first = trainer.Update(batch).loss.baseline_loss;
  float last = first;
  for (int i = 0; i < 100; ++i) last = trainer.Update(batch).loss.baseline_loss;
  EXPECT_LT(last, 0.5f * first);
}

// The linear schedule: the full rate at update 0, half at the midpoint, 0 from the end on
// (and the parameters stop changing); it continues from a restored checkpoint's counter.
TEST(SolverTrainerTest, LearningRateAnnealsLinearlyToZero) {
  const models::SolverNetConfig c = TinyNet();
  TrainerOptions o = Options();
  o.lr_anneal_updates = 4;
  SolverTrainer trainer(c, o, 1);
  const TrajectoryBatch batch = RandomBatch(c, 4, 2, 5);
  EXPECT_FLOAT_EQ(trainer.learning_rate(), 1e-3f);
  trainer.Update(batch);
  trainer.Update(batch);
  EXPECT_FLOAT_EQ(trainer.learning_rate(), 0.5e-3f);
  SolverTrainer restored(c, o, 2);
  ASSERT_TRUE(restored.Restore(trainer.MakeCheckpoint()).ok());
  EXPECT_FLOAT_EQ(restored.learning_rate(), 0.5e-3f);
  trainer.Update(batch);
  trainer.Update(batch);
  EXPECT_EQ(trainer.learning_rate(), 0.f);
  const std::vector<float> before(trainer.store().values().begin(), trainer.store().values().end());
  trainer.Update(batch);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), trainer.store().values().begin()));
}

TEST(SolverTrainerTest, NegativeAnnealIsAnError) {
  Config cfg;
  const Status s = cfg.Set("learner.lr_anneal_updates", "-1");  // refused by the schema's range
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("learner.lr_anneal_updates"), std::string::npos) << s.message();
}

// learner.bootstrap_time_limit switches the loss's bootstrap at episodes cut by their step
// limit (impala_loss_test checks what it does); off unless set.
TEST(SolverTrainerTest, BootstrapTimeLimitKeyReachesTheLossOptions) {
  Config cfg;
  Result<TrainerOptions> off = TrainerOptions::FromConfig(cfg);
  ASSERT_TRUE(off.ok()) << off.status().message();
  EXPECT_FALSE(off->loss.bootstrap_time_limit);
  ASSERT_TRUE(cfg.Set("learner.bootstrap_time_limit", "true").ok());
  Result<TrainerOptions> on = TrainerOptions::FromConfig(cfg);
  ASSERT_TRUE(on.ok()) << on.status().message();
  EXPECT_TRUE(on->loss.bootstrap_time_limit);
}

// Each learner loop key fills its own member of LearnerOptions.
TEST(LearnerOptionsTest, EveryLoopKeyFillsItsMember) {
  Config cfg;
  for (const char* kv : {"learner.batch_size=7", "learner.publish_every=3", "learner.checkpoint_interval_s=2.5",
                         "learner.max_updates=11", "learner.threads=2", "learner.checkpoint_every_updates=5",
                         "learner.update_trace=true", "learner.keep_checkpoints=4"}) {
    const std::string s = kv;
    const size_t eq = s.find('=');
    ASSERT_TRUE(cfg.Set(s.substr(0, eq), s.substr(eq + 1)).ok()) << s;
  }
  Result<LearnerOptions> o = LearnerKeys().Read(cfg);
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->batch_size, 7);
  EXPECT_EQ(o->publish_every, 3);
  EXPECT_DOUBLE_EQ(o->checkpoint_interval_s, 2.5);
  EXPECT_EQ(o->max_updates, 11);
  EXPECT_EQ(o->threads, 2);
  EXPECT_EQ(o->checkpoint_every_updates, 5);
  EXPECT_TRUE(o->update_trace);
  EXPECT_EQ(o->keep_checkpoints, 4);
}

}  // namespace
}  // namespace ssc::solver
