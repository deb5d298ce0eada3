// Received trajectories are read in place from their serialized bytes (cdr_view.h): what the
// view shows equals what was written, the view points into the serialized buffer (no copy),
// and a malformed buffer is an error, never a crash or an out-of-bounds read.
#include <gtest/gtest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstring>
#include <vector>

#include "common/dds/cdr_view.h"
#include "deploy/tools/synthetic.h"
#include "tests/unit/dds/generated_bytes.h"

namespace ssc::dds {
namespace {

const TrajectoryShape kShape{.unroll_length = 4, .height = 6, .width = 5, .channels = 3,
                             .num_actions = 3, .goal_dim = 2, .state_size = 8};

class CdrViewTest : public ::testing::Test {
 protected:
  SyntheticTrajectory synth_{kShape, /*actor_id=*/7};
  std::vector<uint8_t> bytes_ = GeneratedTypeBytes(synth_.Make(/*run_id=*/99, /*sequence=*/5, /*env_index=*/3), /*domain_id=*/203);
};

TEST_F(CdrViewTest, ViewEqualsTheWrittenSampleAndPointsIntoTheBuffer) {
  ASSERT_GT(bytes_.size(), 4u);
  Trajectory t;
  ASSERT_TRUE(ParseTrajectoryCdr(bytes_.data(), bytes_.size(), &t).ok());
  EXPECT_EQ(t.actor_id, 7u);
  EXPECT_EQ(t.env_index, 3);
  EXPECT_EQ(t.run_id, 99u);
  EXPECT_EQ(t.sequence, 5u);
  EXPECT_EQ(t.schema, kSchemaVersion);
  EXPECT_EQ(CompareSynthetic(t, synth_), "");
  const uint8_t* lo = bytes_.data();
  const uint8_t* hi = lo + bytes_.size();
  const auto inside = [&](const void* p) { return p >= lo && p < hi; };
  EXPECT_TRUE(inside(t.observations._buffer));
  EXPECT_TRUE(inside(t.goals._buffer));
  EXPECT_TRUE(inside(t.initial_state._buffer));
  EXPECT_FALSE(t.observations._release);
}

TEST_F(CdrViewTest, EveryTruncationIsAnError) {
  for (size_t n = 0; n < bytes_.size(); ++n) {
    std::vector<uint8_t> cut(bytes_.begin(), bytes_.begin() + static_cast<std::ptrdiff_t>(n));
    Trajectory t;
    EXPECT_FALSE(ParseTrajectoryCdr(cut.data(), cut.size(), &t).ok()) << "length " << n;
  }
}

TEST_F(CdrViewTest, RejectsUnknownEncapsulation) {
  std::vector<uint8_t> b = bytes_;
  b[1] = 0x00;  // big-endian CDR
  Trajectory t;
  const Status s = ParseTrajectoryCdr(b.data(), b.size(), &t);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("encapsulation"), std::string::npos) << s.message();
}

TEST_F(CdrViewTest, RejectsALengthThatOverrunsTheSample) {
  // observations' length word follows the 7 uint16 shape fields: header 4 + 48 bytes in.
  std::vector<uint8_t> b = bytes_;
  uint32_t n = 0;
  std::memcpy(&n, b.data() + 4 + 48, 4);
  ASSERT_EQ(n, uint32_t((kShape.unroll_length + 1) * kShape.height * kShape.width * kShape.channels));
  n = 0x7fffffff;
  std::memcpy(b.data() + 4 + 48, &n, 4);
  Trajectory t;
  const Status s = ParseTrajectoryCdr(b.data(), b.size(), &t);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("observations"), std::string::npos) << s.message();
}

TEST_F(CdrViewTest, RejectsABooleanThatIsNotZeroOrOne) {
  Trajectory good;
  ASSERT_TRUE(ParseTrajectoryCdr(bytes_.data(), bytes_.size(), &good).ok());
  std::vector<uint8_t> b = bytes_;
  const size_t at = static_cast<size_t>(reinterpret_cast<const uint8_t*>(good.episode_start._buffer) - bytes_.data());
  b[at] = 2;
  Trajectory t;
  const Status s = ParseTrajectoryCdr(b.data(), b.size(), &t);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("episode_start"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace ssc::dds
