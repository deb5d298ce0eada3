// Its own binary: a requested shutdown cannot be taken back within a process.
#include <gtest/gtest.h>

#include <string>

#include "common/base/shutdown.h"
#include "common/process/learner_loop.h"
#include "tests/unit/process/learner_loop_test_util.h"

namespace ssc::process::testing {
namespace {

TEST_F(LearnerLoopTest, AShutdownStopsAfterTheStepAndWritesTheShutdownCheckpoint) {
  FakeLearner learner;
  learner.on_step = [](int64_t step) {
    if (step == 5) Shutdown::Request();  // as SIGTERM during step 5
  };
  ASSERT_TRUE(Run(learner, Options(/*max_steps=*/100, /*publish_every=*/10)).ok());
  EXPECT_EQ(learner.steps(), 5);
  EXPECT_EQ(params_.versions, (std::vector<int64_t>{0, 5}));
  EXPECT_EQ(learner.report_finals, (std::vector<bool>{true}));
  EXPECT_EQ(NewestCheckpointStep(), 5);
  const std::string log = Log();
  EXPECT_NE(log.find("fake checkpoint at update 5 (shutdown"), std::string::npos) << log;
  EXPECT_NE(log.find("fake_learner stopping at update 5 (5 this run)"), std::string::npos) << log;
}

}  // namespace
}  // namespace ssc::process::testing
