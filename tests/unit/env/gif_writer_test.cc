#include "env/tools/gif_writer.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>

#include "common/base/rng.h"

namespace ssc::env {
namespace {

TEST(GifWriterTest, LzwRoundTripsRunsAndNoise) {
  Rng rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<uint8_t> idx(1 + rng.UniformInt(40000));
    const int colours = 1 + static_cast<int>(rng.UniformInt(256));
    const bool runs = trial % 2 == 0;
    uint8_t v = 0;
    for (auto& x : idx) {
      if (!runs || rng.UniformInt(50) == 0) v = static_cast<uint8_t>(rng.UniformInt(colours));
      x = v;
    }
    const auto code = GifLzwEncode(idx);
    std::vector<uint8_t> back;
    ASSERT_TRUE(GifLzwDecode(code, back));
    ASSERT_EQ(back, idx) << "trial " << trial;
    if (runs) {
      EXPECT_LT(code.size(), idx.size() / 3);  // runs compress
    }
  }
}

TEST(GifWriterTest, WritesAWellFormedFile) {
  const std::string path = ::testing::TempDir() + "/gif_writer_test.gif";
  GifWriter w;
  ASSERT_TRUE(w.Open(path, 4, 2, 10).ok());
  std::vector<uint8_t> frame(4 * 2 * 3, 0);
  frame[0] = 255;
  ASSERT_TRUE(w.AddFrame(frame).ok());
  ASSERT_TRUE(w.AddFrame(frame).ok());
  ASSERT_TRUE(w.Close().ok());
  EXPECT_EQ(w.quantised_frames(), 0);
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 13u);
  EXPECT_EQ(std::string(bytes.begin(), bytes.begin() + 6), "GIF89a");
  EXPECT_EQ(bytes[6], 4);
  EXPECT_EQ(bytes[8], 2);
  EXPECT_EQ(bytes.back(), 0x3B);
  std::remove(path.c_str());
  GifWriter bad;
  EXPECT_FALSE(bad.Open("/nonexistent-dir/x.gif", 4, 2, 10).ok());
}

}  // namespace
}  // namespace ssc::env
