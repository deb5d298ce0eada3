// The fuzz target's entry (tests/bench/fuzz/cdr_fuzz_entry.h) in the normal build: every seed
// is a valid sample the validators accept, every reproducer the fuzz job ever found
// (tests/bench/fuzz/regressions/) runs without a finding, and so does every one-byte
// corruption and truncation of every seed. A finding aborts this test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "tests/bench/fuzz/cdr_fuzz_entry.h"

namespace ssc::dds::fuzz {
namespace {

class CdrFuzzReplayTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { seeds_ = SeedInputs(/*domain_id=*/206); }
  static std::vector<std::vector<uint8_t>> seeds_;
};
std::vector<std::vector<uint8_t>> CdrFuzzReplayTest::seeds_;

TEST_F(CdrFuzzReplayTest, EverySeedIsAccepted) {
  ASSERT_EQ(seeds_.size(), 14u);  // 2 encodings x (3 trajectories, 3 episode results, 1 parameters)
  for (size_t i = 0; i < seeds_.size(); ++i) {
    EXPECT_EQ(RunCdrInputVerdict(seeds_[i].data(), seeds_[i].size()), Verdict::kAccepted) << "seed " << i;
  }
}

TEST_F(CdrFuzzReplayTest, EveryOneByteCorruptionAndTruncationRuns) {
  int accepted = 0, total = 0;
  for (const auto& seed : seeds_) {
    for (size_t at = 1; at < seed.size(); ++at) {
      for (uint8_t flip : {uint8_t(0x01), uint8_t(0x80), uint8_t(0xff)}) {
        std::vector<uint8_t> b = seed;
        b[at] ^= flip;
        accepted += RunCdrInputVerdict(b.data(), b.size()) == Verdict::kAccepted;
        ++total;
      }
      accepted += RunCdrInputVerdict(seed.data(), at) == Verdict::kAccepted;
      ++total;
    }
  }
  // Most corruptions land in bulk bytes (observations) and stay valid; the rest are caught.
  EXPECT_GT(accepted, 0);
  EXPECT_LT(accepted, total);
}

TEST(CdrFuzzRegressionsTest, EveryReproducerRunsWithoutAFinding) {
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(SSC_FUZZ_REGRESSIONS_DIR)) {
    if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
    std::ifstream f(entry.path(), std::ios::binary);
    const std::vector<uint8_t> b((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    (void)RunCdrInputVerdict(b.data(), b.size());
    ++n;
  }
  SUCCEED() << n << " reproducers";
}

}  // namespace
}  // namespace ssc::dds::fuzz
