// Received trajectories, episode results and parameters are read in place from their serialized bytes (cdr_view.h): what the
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
  std::vector<uint8_t> bytes_ = GeneratedTypeBytesOrFail(synth_.Make(/*run_id=*/99, /*sequence=*/5, /*env_index=*/3), /*domain_id=*/203);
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

// Episode results and parameters take the same path (topic.h CdrView), in both encodings
// Cyclone writes.
class CdrViewOtherTypesTest : public ::testing::TestWithParam<bool> {};

TEST_P(CdrViewOtherTypesTest, EpisodeResultViewEqualsTheWrittenSample) {
  const EpisodeShape shape{.height = 4, .width = 4, .channels = 3, .cond_size = 48, .goal_dim = 3};
  SyntheticEpisode synth(shape, /*actor_id=*/4);
  for (uint64_t seq : {0, 1, 2}) {  // with and without achieved and desired goals
    const std::vector<uint8_t> bytes = GeneratedTypeBytesOrFail(synth.Make(/*run_id=*/8, seq), 205, GetParam());
    EpisodeResult e;
    const Status s = ParseEpisodeResultCdr(bytes.data(), bytes.size(), &e);
    ASSERT_TRUE(s.ok()) << s.message();
    EXPECT_EQ(e.sequence, seq);
    EXPECT_EQ(e.run_id, 8u);
    EXPECT_EQ(CompareSynthetic(e, synth), "");
    EXPECT_TRUE(e.goal._buffer >= static_cast<const void*>(bytes.data()) &&
                e.goal._buffer < static_cast<const void*>(bytes.data() + bytes.size()));
    for (size_t n = 0; n < bytes.size(); ++n) {
      std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
      EXPECT_FALSE(ParseEpisodeResultCdr(cut.data(), cut.size(), &e).ok()) << "length " << n;
    }
  }
}

TEST_P(CdrViewOtherTypesTest, ParametersViewEqualsTheWrittenSample) {
  SyntheticParameters synth(16);
  synth.model = "setter goal_box=0:16,0:16";
  const std::vector<uint8_t> bytes = GeneratedTypeBytesOrFail(synth.Make(/*learner_run_id=*/5, 7, 42), 205, GetParam());
  Parameters p;
  const Status s = ParseParametersCdr(bytes.data(), bytes.size(), &p);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(p.version, 7);
  EXPECT_EQ(p.layout_hash, 42u);
  EXPECT_STREQ(p.model, "setter goal_box=0:16,0:16");
  EXPECT_EQ(CompareSynthetic(p, synth), "");
  const size_t at = static_cast<size_t>(p.model - reinterpret_cast<const char*>(bytes.data()));
  const size_t model_length = std::strlen(p.model);
  for (size_t n = 0; n < bytes.size(); ++n) {
    std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    EXPECT_FALSE(ParseParametersCdr(cut.data(), cut.size(), &p).ok()) << "length " << n;
  }
  // The model string's terminator is where its length says, or the sample is malformed.
  std::vector<uint8_t> b = bytes;
  b[at + model_length] = 'x';
  EXPECT_FALSE(ParseParametersCdr(b.data(), b.size(), &p).ok());
  b = bytes;
  b[at + 3] = '\0';
  EXPECT_FALSE(ParseParametersCdr(b.data(), b.size(), &p).ok());
}

TEST(CdrViewEnumTest, GoalSourceWithoutEnumeratorIsMalformed) {
  const EpisodeShape shape{.height = 0, .width = 0, .channels = 0, .cond_size = 0, .goal_dim = 2};
  SyntheticEpisode synth(shape, 1);
  const EpisodeResult& m = synth.Make(1, 2);  // an even sequence: with a desired goal
  const std::vector<uint8_t> bytes = GeneratedTypeBytesOrFail(m, 205);
  EpisodeResult e;
  ASSERT_TRUE(ParseEpisodeResultCdr(bytes.data(), bytes.size(), &e).ok());
  ASSERT_EQ(e.desired_goal._length, 2u);
  // goal_source is the 4 bytes before desired_goal's length word, which precedes its floats
  // (the view points into the bytes; goal_id follows them).
  const size_t len_at = static_cast<size_t>(reinterpret_cast<const uint8_t*>(e.desired_goal._buffer) - bytes.data()) - 4;
  std::vector<uint8_t> b = bytes;
  uint32_t v = 0;
  std::memcpy(&v, b.data() + len_at - 4, 4);
  ASSERT_EQ(v, uint32_t(m.goal_source));
  v = uint32_t(kGoalEval) + 1;
  std::memcpy(b.data() + len_at - 4, &v, 4);
  const Status s = ParseEpisodeResultCdr(b.data(), b.size(), &e);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("goal_source"), std::string::npos) << s.message();
}

INSTANTIATE_TEST_SUITE_P(Encodings, CdrViewOtherTypesTest, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "xcdr2" : "xcdr1"; });

}  // namespace
}  // namespace ssc::dds
