// Every received sample passes a validator: good ones are accepted, each kind of bad one is
// rejected with its own counter, and nothing aborts.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "deploy/tools/synthetic.h"
#include "common/dds/validate.h"

namespace ssc::dds {
namespace {

const TrajectoryShape kShape{.unroll_length = 4, .height = 6, .width = 5, .channels = 3,
                             .num_actions = 3, .goal_dim = 2, .state_size = 8};

class TrajectoryValidatorTest : public ::testing::Test {
 protected:
  std::shared_ptr<RejectCounters> counters_ = std::make_shared<RejectCounters>();
  TrajectoryValidator validator_{kShape, counters_};
  SyntheticTrajectory synth_{kShape, /*actor_id=*/7};
  // A good sample (sequence `seq`) whose buffers the test may then corrupt.
  Trajectory Good(uint64_t seq, uint64_t run = 1) { return synth_.Make(run, seq); }
  void ExpectRejected(const Trajectory& t, const char* reason) {
    const uint64_t before = counters_->Get(reason);
    EXPECT_FALSE(validator_.Accept(t)) << reason;
    EXPECT_EQ(counters_->Get(reason), before + 1) << reason;
  }
};

TEST_F(TrajectoryValidatorTest, AcceptsGoodSamplesInOrder) {
  for (uint64_t s = 0; s < 5; ++s) EXPECT_TRUE(validator_.Accept(Good(s)));
  EXPECT_EQ(counters_->Total(), 0u);
}

TEST_F(TrajectoryValidatorTest, RejectsWrongSchema) {
  Trajectory t = Good(0);
  t.schema = kSchemaVersion + 1;
  ExpectRejected(t, "wrong_schema");
}

TEST_F(TrajectoryValidatorTest, RejectsHeaderShapeMismatch) {
  Trajectory t = Good(0);
  t.obs_width = 6;
  ExpectRejected(t, "bad_shape");
}

TEST_F(TrajectoryValidatorTest, RejectsShortAndOversizedSequences) {
  Trajectory t = Good(0);
  t.observations._length -= 1;
  ExpectRejected(t, "bad_length");
  t = Good(0);
  t.rewards._length = 3;
  ExpectRejected(t, "bad_length");
  // Longer than the shape allows: a separate reason (memory safety of consumers).
  std::vector<float> big(100, 0.f);
  t = Good(0);
  Borrow(t.behaviour_logits, big);
  ExpectRejected(t, "oversized");
  t = Good(0);
  std::vector<uint8_t> flags(kShape.unroll_length + 2, 0);
  BorrowBools(t.episode_start, flags);
  ExpectRejected(t, "oversized");
}

TEST_F(TrajectoryValidatorTest, RejectsNonFiniteFloats) {
  Trajectory t = Good(0);
  synth_.rewards[1] = std::numeric_limits<float>::quiet_NaN();
  ExpectRejected(t, "non_finite");
  t = Good(0);
  synth_.initial_state[3] = std::numeric_limits<float>::infinity();
  ExpectRejected(t, "non_finite");
}

TEST_F(TrajectoryValidatorTest, RejectsDiscountOutOfRangeAndBadAction) {
  Trajectory t = Good(0);
  synth_.discounts[0] = 1.5f;
  ExpectRejected(t, "bad_discount");
  t = Good(0);
  synth_.actions[2] = kShape.num_actions;
  ExpectRejected(t, "bad_action");
  t = Good(0);
  synth_.actions[2] = -1;
  ExpectRejected(t, "bad_action");
}

TEST_F(TrajectoryValidatorTest, RejectsATruncationThatDoesNotEndTheEpisode) {
  // Sequence 0 is cut by the step limit at step 0 (discount 0, observation 1 starts anew).
  Trajectory t = Good(0);
  ASSERT_EQ(synth_.truncated[0], 1);
  EXPECT_TRUE(validator_.Accept(t));
  t = Good(1);
  synth_.truncated[0] = 1;
  synth_.discounts[0] = 0.f;
  synth_.episode_start[1] = 1;
  EXPECT_TRUE(validator_.Accept(t));
  t = Good(2);
  synth_.truncated[1] = 1;  // discount 1: the trace would run into the next episode
  ASSERT_EQ(synth_.discounts[1], 1.f);
  ExpectRejected(t, "bad_truncation");
  t = Good(3);
  synth_.truncated[1] = 1;
  synth_.discounts[1] = 0.f;  // but observation 2 still continues the episode
  ASSERT_EQ(synth_.episode_start[2], 0);
  ExpectRejected(t, "bad_truncation");
}

TEST_F(TrajectoryValidatorTest, SequenceStrictlyIncreasingPerWriterRun) {
  EXPECT_TRUE(validator_.Accept(Good(3)));
  ExpectRejected(Good(3), "old_sequence");
  ExpectRejected(Good(2), "old_sequence");
  EXPECT_TRUE(validator_.Accept(Good(5)));  // gaps are fine (a writer may drop on timeout)
  // A restarted actor (new run_id) starts again from 0.
  EXPECT_TRUE(validator_.Accept(Good(0, /*run=*/2)));
  // A rejected sample does not advance the sequence.
  Trajectory bad = Good(9);
  bad.schema = 0;
  EXPECT_FALSE(validator_.Accept(bad));
  EXPECT_TRUE(validator_.Accept(Good(6)));
}

TEST(RejectCountersTest, JsonListsEveryReason) {
  RejectCounters c;
  c.Count("t", "bad_length", "x");
  c.Count("t", "bad_length", "y");
  c.Count("t", "non_finite", "z");
  EXPECT_EQ(c.Get("bad_length"), 2u);
  EXPECT_EQ(c.Total(), 3u);
  EXPECT_EQ(c.ToJson().Str(), "{\"bad_length\":2,\"non_finite\":1}");
}

TEST(EpisodeValidatorTest, AcceptsGoodAndRejectsBad) {
  auto counters = std::make_shared<RejectCounters>();
  const EpisodeShape shape{/*height=*/4, /*width=*/4, /*channels=*/3, /*cond_size=*/48, /*goal_dim=*/3};
  EpisodeValidator v(shape, counters);
  SyntheticEpisode synth(shape, /*actor_id=*/2);
  for (uint64_t s = 0; s < 4; ++s) EXPECT_TRUE(v.Accept(synth.Make(1, s)));
  EXPECT_EQ(counters->Total(), 0u);

  EpisodeResult e = synth.Make(1, 10);
  e.first_observation._length = 0;  // may be empty
  e.conditioning._length = 0;       // may be empty
  EXPECT_TRUE(v.Accept(e));

  e = synth.Make(1, 11);
  e.goal._length = 2;
  EXPECT_FALSE(v.Accept(e));
  EXPECT_EQ(counters->Get("bad_length"), 1u);

  e = synth.Make(1, 12);
  e.feasibility = std::nanf("");
  EXPECT_FALSE(v.Accept(e));
  EXPECT_EQ(counters->Get("non_finite"), 1u);

  e = synth.Make(1, 13);
  e.feasibility = 1.5f;
  EXPECT_FALSE(v.Accept(e));
  EXPECT_EQ(counters->Get("bad_feasibility"), 1u);
  e = synth.Make(1, 14);
  e.goal_source = static_cast<GoalSource>(5 + 1);
  EXPECT_FALSE(v.Accept(e));
  EXPECT_EQ(counters->Get("bad_goal_source"), 1u);

  EXPECT_FALSE(v.Accept(synth.Make(1, 3)));
  EXPECT_EQ(counters->Get("old_sequence"), 1u);

  e = synth.Make(1, 20);
  e.schema = 0;
  EXPECT_FALSE(v.Accept(e));
  EXPECT_EQ(counters->Get("wrong_schema"), 1u);
}

TEST(GoalBoxTest, MarginIsAFractionOfEachDimensionsWidth) {
  const GoalBox box{{0.f, -1.f}, {16.f, 1.f}};
  const float m0 = kGoalBoxMargin * 16.f, m1 = kGoalBoxMargin * 2.f;
  EXPECT_EQ(box.FirstOutside(std::vector<float>{0.f, -1.f, 16.f, 1.f}), -1);
  EXPECT_EQ(box.FirstOutside(std::vector<float>{-0.99f * m0, 1.f + 0.99f * m1}), -1);
  EXPECT_EQ(box.FirstOutside(std::vector<float>{8.f, 0.f, 16.f + 1.01f * m0, 0.f}), 2);
  EXPECT_EQ(box.FirstOutside(std::vector<float>{8.f, -1.f - 1.01f * m1}), 1);
  EXPECT_EQ(box.FirstOutside(std::vector<float>{1e30f, 0.f}), 0);
  EXPECT_EQ(box.FirstOutside(std::vector<float>{std::nanf(""), 0.f}), 0);
  EXPECT_EQ(GoalBox{}.FirstOutside(std::vector<float>{1e30f}), -1);  // no box: unchecked
}

// The goal box, value ranges and versions of an episode result; each with its own reason.
TEST(EpisodeValidatorTest, ValuesOutsideTheirRangesAreRejectedByReason) {
  auto counters = std::make_shared<RejectCounters>();
  // SyntheticEpisode: goals in [-1, 1], achieved and desired goals and conditioning in [0, 1],
  // episodes of 10..59 steps.
  const EpisodeShape shape{.height = 2, .width = 2, .channels = 3, .cond_size = 48, .goal_dim = 3,
                           .goal_box = {{-1.f, -1.f, -1.f}, {1.f, 1.f, 1.f}}, .max_episode_length = 60};
  EpisodeValidator v(shape, counters);
  SyntheticEpisode synth(shape, /*actor_id=*/2);
  uint64_t seq = 0;
  for (; seq < 6; ++seq) EXPECT_TRUE(v.Accept(synth.Make(1, seq)));
  EXPECT_EQ(counters->Total(), 0u);
  const auto rejected = [&](const char* reason, auto corrupt) {
    EpisodeResult e = synth.Make(1, ++seq);
    corrupt(e);
    std::string detail;
    EXPECT_EQ(v.Check(e, &detail), reason) << detail;
    EXPECT_FALSE(v.Accept(e));
    EXPECT_EQ(counters->Get(reason), 1u) << reason;
  };
  rejected("goal_out_of_box", [&](EpisodeResult&) { synth.goal[1] = 1e30f; });
  EpisodeResult below = synth.Make(1, ++seq);
  synth.goal[0] = -1.2f;  // 10% of the width below the box
  EXPECT_EQ(v.Check(below), "goal_out_of_box");
  rejected("achieved_goal_out_of_box", [&](EpisodeResult& e) {
    e.has_achieved_goal = true;
    Borrow(e.achieved_goal, synth.achieved_goal);
    synth.achieved_goal[2] = 1e30f;
  });
  rejected("desired_goal_out_of_box", [&](EpisodeResult& e) {
    Borrow(e.desired_goal, synth.desired_goal);
    synth.desired_goal[0] = -1e30f;
  });
  rejected("conditioning_out_of_range", [&](EpisodeResult&) { synth.conditioning[7] = 2.f; });
  rejected("bad_feasibility", [&](EpisodeResult& e) { e.feasibility = -0.5f; });
  rejected("bad_version", [&](EpisodeResult& e) { e.setter_version = -2; });
  rejected("bad_episode_length", [&](EpisodeResult& e) { e.episode_length = 61; });
  rejected("non_finite", [&](EpisodeResult&) { synth.conditioning[0] = std::nanf(""); });
  // A Goal GAN goal carries its id (its repeated attempts are labelled together); no other does.
  rejected("bad_goal_id", [&](EpisodeResult& e) {
    e.goal_source = kGoalGan;
    e.goal_id = 0;
  });
  for (const GoalSource other : {kGoalUniform, kGoalSetter, kGoalEval}) {
    EpisodeResult e = synth.Make(1, ++seq);
    e.goal_source = other;
    e.goal_id = 7;
    EXPECT_EQ(v.Check(e), "bad_goal_id") << GoalSourceName(other);
  }
  EpisodeResult gan = synth.Make(1, ++seq);
  gan.goal_source = kGoalGan;
  gan.goal_id = 12;
  EXPECT_TRUE(v.Accept(gan));
  // "No parameters yet" (-1) and an episode at the step limit are valid.
  EpisodeResult e = synth.Make(1, ++seq);
  e.setter_version = e.solver_version = -1;
  e.episode_length = 60;
  EXPECT_TRUE(v.Accept(e));
  e = synth.Make(1, ++seq);
  e.episode_length = 0;
  EXPECT_EQ(v.Check(e), "bad_episode_length");
}

TEST_F(TrajectoryValidatorTest, GoalsOutsideTheBoxAndNegativeVersionsRejected) {
  // SyntheticTrajectory's goals lie in [0, 1].
  TrajectoryValidator boxed(kShape, counters_, GoalBox{{0.f, 0.f}, {1.f, 1.f}});
  EXPECT_TRUE(boxed.Accept(Good(0)));
  Trajectory t = Good(1);
  synth_.goals[synth_.goals.size() - 1] = 1e30f;  // the last step's goal
  std::string detail;
  EXPECT_EQ(boxed.Check(t, &detail), "goal_out_of_box");
  EXPECT_NE(detail.find("goals[9]"), std::string::npos) << detail;
  t = Good(1);
  t.policy_version = -2;
  EXPECT_EQ(boxed.Check(t), "bad_version");
  t = Good(1);
  t.policy_version = -1;  // no parameters yet
  EXPECT_EQ(boxed.Check(t), "");
}

// Ordering state is bounded: a flood of fresh run ids cannot grow it past kMaxTrackedWriters,
// and writers it still tracks keep their order.
TEST_F(TrajectoryValidatorTest, OrderingStateStaysBounded) {
  for (uint64_t run = 1; run <= kMaxTrackedWriters + 100; ++run) ASSERT_TRUE(validator_.Accept(Good(5, run)));
  // The newest writer is still tracked: its old sequence is refused.
  EXPECT_EQ(validator_.Check(Good(5, kMaxTrackedWriters + 100)), "old_sequence");
  // One of the first ones was forgotten: its sample is accepted again.
  EXPECT_EQ(validator_.Check(Good(5, 1)), "");
}

TEST(ParametersValidatorTest, LayoutVersionAndContent) {
  auto counters = std::make_shared<RejectCounters>();
  ParametersValidator v(/*expected_layout_hash=*/42, /*expected_size=*/16, counters);
  SyntheticParameters p(16);
  EXPECT_TRUE(v.Accept(p.Make(/*learner_run_id=*/1, /*version=*/1, 42)));
  EXPECT_TRUE(v.Accept(p.Make(1, 3, 42)));

  EXPECT_FALSE(v.Accept(p.Make(1, 3, 42)));
  EXPECT_FALSE(v.Accept(p.Make(1, 2, 42)));
  EXPECT_EQ(counters->Get("old_version"), 2u);
  // A restarted learner (new run id) resumes its version counter from a checkpoint.
  EXPECT_TRUE(v.Accept(p.Make(2, 3, 42)));

  EXPECT_FALSE(v.Accept(p.Make(1, 9, 43)));
  EXPECT_EQ(counters->Get("layout_mismatch"), 1u);

  Parameters bad = p.Make(1, 10, 42);
  p.blob[5] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_FALSE(v.Accept(bad));
  EXPECT_EQ(counters->Get("non_finite"), 1u);

  SyntheticParameters big(17);
  EXPECT_FALSE(v.Accept(big.Make(1, 11, 42)));
  EXPECT_EQ(counters->Get("oversized"), 1u);

  EXPECT_FALSE(v.Accept(p.Make(3, -1, 42)));
  EXPECT_EQ(counters->Get("bad_version"), 1u);

  bad = p.Make(1, 12, 42);
  bad.schema = 7;
  EXPECT_FALSE(v.Accept(bad));
  EXPECT_EQ(counters->Get("wrong_schema"), 1u);
  // The rejected versions did not advance the counter.
  EXPECT_TRUE(v.Accept(p.Make(1, 4, 42)));
}

// The model name carries what the layout hash does not see (the setter's edge margin, say): a
// snapshot under another name is counted and dropped, and the detail names the differing word.
TEST(ParametersValidatorTest, ModelNameMustMatchWhenExpected) {
  auto counters = std::make_shared<RejectCounters>();
  const std::string mine = "setter setter.edge_margin=0.01 setter.feature_scale=0.1 goal_box=0:16,0:16";
  ParametersValidator v(/*expected_layout_hash=*/42, /*expected_size=*/16, counters, mine);
  SyntheticParameters p(16);
  p.model = mine;
  EXPECT_TRUE(v.Accept(p.Make(1, 1, 42)));

  p.model = "setter setter.edge_margin=0.02 setter.feature_scale=0.1 goal_box=0:16,0:16";
  std::string detail;
  EXPECT_EQ(v.Check(p.Make(1, 2, 42), &detail), "model_mismatch");
  EXPECT_EQ(detail, "model 'setter' publishes setter.edge_margin=0.02 where this process has setter.edge_margin=0.01");
  p.model = "setter setter.edge_margin=0.01 setter.feature_scale=0.1";
  EXPECT_EQ(v.Check(p.Make(1, 3, 42), &detail), "model_mismatch");
  EXPECT_EQ(detail, "model 'setter' publishes (nothing) where this process has goal_box=0:16,0:16");
  EXPECT_FALSE(v.Accept(p.Make(1, 4, 42)));
  EXPECT_EQ(counters->Get("model_mismatch"), 1u);
  // The dropped versions did not advance the counter; the right model is accepted again.
  p.model = mine;
  EXPECT_TRUE(v.Accept(p.Make(1, 2, 42)));

  // Without an expected name any model is accepted.
  ParametersValidator any(42, 16, counters);
  p.model = "something else";
  EXPECT_TRUE(any.Accept(p.Make(1, 1, 42)));
}

TEST(StatusValidatorTest, NullStringsRejected) {
  auto counters = std::make_shared<RejectCounters>();
  StatusValidator v(counters);
  std::string role = "actor", host = "h", counters_json = "{}", err = "";
  StatusMessage s{};
  Borrow(s.role, role);
  Borrow(s.host, host);
  Borrow(s.counters_json, counters_json);
  Borrow(s.last_error, err);
  s.schema = kSchemaVersion;
  EXPECT_TRUE(v.Accept(s));
  s.uptime_s = -1;
  EXPECT_FALSE(v.Accept(s));
  EXPECT_EQ(counters->Get("bad_value"), 1u);
  s.uptime_s = 0;
  s.host = nullptr;
  EXPECT_FALSE(v.Accept(s));
  EXPECT_EQ(counters->Get("missing_field"), 1u);
}

}  // namespace
}  // namespace ssc::dds
