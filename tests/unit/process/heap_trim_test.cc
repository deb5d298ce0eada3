#include "common/process/heap_trim.h"

#include <malloc.h>

#include <cstring>
#include <vector>

#include <gtest/gtest.h>

namespace ssc::process {
namespace {

// The heap as the DDS node leaves it (mallopt in common/dds/node.cc): large blocks from the
// heap, no automatic trim. Blocks freed between blocks still in use stay resident until a trim.
TEST(HeapTrimTest, TrimReturnsFreePagesInsideTheHeap) {
  ASSERT_EQ(mallopt(M_MMAP_THRESHOLD, 32 << 20), 1);
  ASSERT_EQ(mallopt(M_TRIM_THRESHOLD, 256 << 20), 1);
  constexpr size_t kBlock = 256 << 10;
  constexpr int kBlocks = 64;  // 16 MB, half of it freed
  std::vector<char*> blocks;
  for (int i = 0; i < kBlocks; ++i) {
    char* b = static_cast<char*>(std::malloc(kBlock));
    ASSERT_NE(b, nullptr);
    std::memset(b, 1, kBlock);  // resident
    blocks.push_back(b);
  }
  for (int i = 0; i < kBlocks; i += 2) {
    std::free(blocks[static_cast<size_t>(i)]);
    blocks[static_cast<size_t>(i)] = nullptr;
  }
  const int64_t before = ResidentBytes();
  ASSERT_GT(before, 0);
  const double seconds = TrimHeap();
  const int64_t after = ResidentBytes();
  EXPECT_GE(seconds, 0.0);
  // 8 MB free in 32 chunks of 256 kB between blocks in use: all but a page or two of each goes.
  EXPECT_GE(before - after, int64_t{6} << 20) << "resident " << before << " -> " << after << " bytes";
  for (char* b : blocks) std::free(b);
}

TEST(HeapTrimTest, TrimmerTrimsOncePerInterval) {
  HeapTrimmer t(10.0, 100.0);
  EXPECT_FALSE(t.MaybeTrim(105.0));
  EXPECT_TRUE(t.MaybeTrim(110.0));
  EXPECT_FALSE(t.MaybeTrim(119.9));
  EXPECT_TRUE(t.MaybeTrim(120.0));
  EXPECT_EQ(t.trims(), 2);
  EXPECT_GE(t.seconds(), 0.0);
}

TEST(HeapTrimTest, ZeroIntervalNeverTrims) {
  HeapTrimmer t(0.0, 0.0);
  EXPECT_FALSE(t.MaybeTrim(1e9));
  EXPECT_EQ(t.trims(), 0);
}

}  // namespace
}  // namespace ssc::process
