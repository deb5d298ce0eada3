#include "common/process/learner_loop.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "tests/unit/process/learner_loop_test_util.h"

namespace ssc::process::testing {
namespace {

TEST_F(LearnerLoopTest, StopsAtMaxStepsPublishingEveryNAndTheUnpublishedLastStep) {
  FakeLearner learner;
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/10, /*publish_every=*/3)).ok());
  EXPECT_EQ(learner.steps(), 10);
  // The initial parameters, every third step, and the last step, which the cadence missed.
  EXPECT_EQ(params_.versions, (std::vector<int64_t>{0, 3, 6, 9, 10}));
  EXPECT_EQ(params_.acks_waited, 1);
  EXPECT_EQ(learner.after_steps, (std::vector<int64_t>{1, 2, 3, 4, 5, 6, 7, 8, 9, 10}));
  EXPECT_EQ(learner.finishes, 1);
  EXPECT_EQ(NewestCheckpointStep(), 10);
  const std::string log = Log();
  EXPECT_NE(log.find("fake checkpoint at update 10 (end"), std::string::npos) << log;
  EXPECT_NE(log.find("fake_learner stopping at update 10 (10 this run)"), std::string::npos) << log;
}

TEST_F(LearnerLoopTest, ALastStepOnTheCadenceIsPublishedOnce) {
  FakeLearner learner;
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/9, /*publish_every=*/3)).ok());
  EXPECT_EQ(params_.versions, (std::vector<int64_t>{0, 3, 6, 9}));
}

TEST_F(LearnerLoopTest, AResumedLearnerContinuesItsCountAndCountsThisRun) {
  FakeLearner learner(/*steps=*/5);
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/8, /*publish_every=*/1)).ok());
  EXPECT_EQ(params_.versions, (std::vector<int64_t>{5, 6, 7, 8}));
  EXPECT_NE(Log().find("fake_learner stopping at update 8 (3 this run)"), std::string::npos) << Log();
}

TEST_F(LearnerLoopTest, TheFinalRecordHoldsTheMetersTheLearnersFieldsAndFinal) {
  FakeLearner learner;
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/4, /*publish_every=*/1)).ok());
  ASSERT_EQ(records_.records.size(), 1u);  // no report fell due before the end
  EXPECT_EQ(learner.report_finals, (std::vector<bool>{true}));
  const std::string& r = records_.records[0];
  EXPECT_NE(r.find(R"("updates":4,"version":4,)"), std::string::npos) << r;
  // Means over the run: loss.total 1..4, lag 1..4 and 2..8; fetch_wait from 8 fetches and Finish.
  EXPECT_NE(r.find(R"("loss":{"total":2.5},"lag":{"min":1,"mean":3.75,"max":8},"fetch_wait":1.222222222)"),
            std::string::npos)
      << r;
  EXPECT_NE(r.find(R"("extra":7,"final":true})"), std::string::npos) << r;
  EXPECT_NE(Log().find("fake progress step 4 loss 2.5"), std::string::npos) << Log();
}

TEST_F(LearnerLoopTest, EachReportShowsTheMetersSinceThePreviousOne) {
  FakeLearner learner;
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/3, /*publish_every=*/1, /*report_interval_s=*/0.0)).ok());
  // One report per fetch (six: three without a batch, three with a step) and the final one.
  ASSERT_EQ(records_.records.size(), 7u);
  EXPECT_NE(records_.records[0].find(R"("loss":{"total":null},"lag":{"min":0,"mean":0,"max":0})"), std::string::npos)
      << records_.records[0];
  EXPECT_NE(records_.records[3].find(R"("loss":{"total":2},"lag":{"min":2,"mean":3,"max":4})"), std::string::npos)
      << records_.records[3];
  EXPECT_NE(records_.records[6].find(R"("loss":{"total":null},"lag":{"min":0,"mean":0,"max":0},"fetch_wait":3)"),
            std::string::npos)
      << records_.records[6];
}

TEST_F(LearnerLoopTest, ANonFiniteLossIsAnErrorNamingTheStepAfterTheFinalSave) {
  FakeLearner learner;
  learner.loss = [](int64_t step) { return step == 4 ? std::numeric_limits<double>::quiet_NaN() : 0.5; };
  LearnerLoopOptions options = Options(/*max_steps=*/10, /*publish_every=*/3);
  options.step_noun = "step";
  options.loss_noun = "fake loss";
  const Status st = Run(learner, std::move(options));
  EXPECT_EQ(st.code(), StatusCode::kInternal);
  EXPECT_EQ(st.message(), "non-finite fake loss at step 4");
  EXPECT_EQ(learner.steps(), 4);
  EXPECT_EQ(learner.after_steps, (std::vector<int64_t>{1, 2, 3}));  // not after the bad step
  // The run ends as any other: final report and checkpoint at the step that failed.
  EXPECT_EQ(learner.report_finals, (std::vector<bool>{true}));
  EXPECT_EQ(NewestCheckpointStep(), 4);
}

TEST_F(LearnerLoopTest, AFetchErrorEndsTheRunWithItAndACancelledFetchWithout) {
  FakeLearner failing;
  failing.fetch_error_at = 5;  // after two steps
  failing.fetch_error = Unavailable("reader gone");
  const Status st = Run(failing, Options(/*max_steps=*/0, /*publish_every=*/1));
  EXPECT_EQ(st.code(), StatusCode::kUnavailable);
  EXPECT_EQ(failing.steps(), 2);
  EXPECT_EQ(NewestCheckpointStep(), 2);

  FakeLearner cancelled;
  cancelled.fetch_error_at = 3;
  cancelled.fetch_error = Cancelled("shutdown");
  EXPECT_TRUE(Run(cancelled, Options(/*max_steps=*/0, /*publish_every=*/1)).ok());
  EXPECT_EQ(cancelled.steps(), 1);
}

TEST_F(LearnerLoopTest, AnAfterStepErrorStopsAtOnceWithoutTheFinalSave) {
  FakeLearner learner;
  learner.after_step_error_at = 2;
  const Status st = Run(learner, Options(/*max_steps=*/10, /*publish_every=*/1));
  EXPECT_EQ(st.code(), StatusCode::kUnavailable);
  EXPECT_EQ(learner.steps(), 2);
  EXPECT_EQ(learner.finishes, 0);
  EXPECT_TRUE(records_.records.empty());
  EXPECT_EQ(NewestCheckpointStep(), -1);
}

}  // namespace
}  // namespace ssc::process::testing
