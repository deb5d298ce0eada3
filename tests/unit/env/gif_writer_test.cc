#include "env/tools/gif_writer.h"

#include <gif_lib.h>
#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

#include "tests/unit/scoped_temp_dir.h"

namespace ssc::env {
namespace {

// A decoded GIF (giflib's DGifSlurp), closed when it goes out of scope.
struct Decoded {
  explicit Decoded(const std::string& path) {
    int err = 0;
    gif = DGifOpenFileName(path.c_str(), &err);
    if (gif != nullptr) slurped = DGifSlurp(gif) == GIF_OK;
  }
  ~Decoded() {
    int err = 0;
    if (gif != nullptr) DGifCloseFile(gif, &err);
  }
  // RGB of pixel (x, y) of frame i, through the frame's local colour table.
  std::vector<uint8_t> Rgb(int i, int x, int y) const {
    const SavedImage& im = gif->SavedImages[i];
    const GifColorType c = im.ImageDesc.ColorMap->Colors[im.RasterBits[y * im.ImageDesc.Width + x]];
    return {c.Red, c.Green, c.Blue};
  }
  GifFileType* gif = nullptr;
  bool slurped = false;
};

// DGifSlurp hands the extensions before an image to that image: the NETSCAPE2.0 block (and its
// sub-block with the loop count, 0 = forever) belongs to the first frame.
bool LoopsForever(const GifFileType* gif) {
  const SavedImage& first = gif->SavedImages[0];
  for (int i = 0; i + 1 < first.ExtensionBlockCount; ++i) {
    const ExtensionBlock& b = first.ExtensionBlocks[i];
    if (b.Function == APPLICATION_EXT_FUNC_CODE && b.ByteCount == 11 && std::memcmp(b.Bytes, "NETSCAPE2.0", 11) == 0) {
      const ExtensionBlock& sub = first.ExtensionBlocks[i + 1];
      return sub.ByteCount == 3 && sub.Bytes[0] == 1 && sub.Bytes[1] == 0 && sub.Bytes[2] == 0;
    }
  }
  return false;
}

TEST(GifWriterTest, WrittenFileDecodesToTheFramesWritten) {
  const test_util::ScopedTempDir tmp;
  const std::string path = tmp.File("gif_writer_test.gif");
  constexpr int kW = 5, kH = 3;
  GifWriter w;
  ASSERT_TRUE(w.Open(path, kW, kH, 12).ok());
  std::vector<uint8_t> a(kW * kH * 3, 0), b(kW * kH * 3, 0);
  a[0] = 255;                                          // (0,0) red
  for (int i = 0; i < kW * kH; ++i) b[3 * i + 2] = 200;  // all blue-ish
  b[3 * (2 * kW + 4) + 1] = 77;                        // (4,2) another colour
  ASSERT_TRUE(w.AddFrame(a).ok());
  ASSERT_TRUE(w.AddFrame(b).ok());
  ASSERT_TRUE(w.AddFrame(a).ok());
  ASSERT_TRUE(w.Close().ok());
  EXPECT_TRUE(w.Close().ok());  // a second Close is a no-op
  EXPECT_EQ(w.quantised_frames(), 0);

  Decoded d(path);
  ASSERT_NE(d.gif, nullptr);
  ASSERT_TRUE(d.slurped) << GifErrorString(d.gif->Error);
  EXPECT_EQ(d.gif->SWidth, kW);
  EXPECT_EQ(d.gif->SHeight, kH);
  ASSERT_EQ(d.gif->ImageCount, 3);
  EXPECT_TRUE(LoopsForever(d.gif));
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(d.gif->SavedImages[i].ImageDesc.Width, kW);
    EXPECT_EQ(d.gif->SavedImages[i].ImageDesc.Height, kH);
    GraphicsControlBlock gcb;
    ASSERT_EQ(DGifSavedExtensionToGCB(d.gif, i, &gcb), GIF_OK);
    EXPECT_EQ(gcb.DelayTime, 12);
  }
  EXPECT_EQ(d.Rgb(0, 0, 0), (std::vector<uint8_t>{255, 0, 0}));
  EXPECT_EQ(d.Rgb(0, 1, 0), (std::vector<uint8_t>{0, 0, 0}));
  EXPECT_EQ(d.Rgb(1, 0, 0), (std::vector<uint8_t>{0, 0, 200}));
  EXPECT_EQ(d.Rgb(1, 4, 2), (std::vector<uint8_t>{0, 77, 200}));
  EXPECT_EQ(d.Rgb(2, 0, 0), (std::vector<uint8_t>{255, 0, 0}));
}

TEST(GifWriterTest, FrameWithMoreThan256ColoursIsQuantised) {
  const test_util::ScopedTempDir tmp;
  const std::string path = tmp.File("gif_writer_quantised.gif");
  constexpr int kW = 32, kH = 16;  // 512 distinct colours
  std::vector<uint8_t> rgb(kW * kH * 3);
  for (int i = 0; i < kW * kH; ++i) {
    rgb[3 * i] = static_cast<uint8_t>(i & 0xff);
    rgb[3 * i + 1] = static_cast<uint8_t>(i >> 8 << 7);
    rgb[3 * i + 2] = 255;
  }
  GifWriter w;
  ASSERT_TRUE(w.Open(path, kW, kH, 10).ok());
  ASSERT_TRUE(w.AddFrame(rgb).ok());
  ASSERT_TRUE(w.Close().ok());
  EXPECT_EQ(w.quantised_frames(), 1);
  Decoded d(path);
  ASSERT_NE(d.gif, nullptr);
  ASSERT_TRUE(d.slurped);
  ASSERT_EQ(d.gif->ImageCount, 1);
  // RGB 3-3-2: red 255 keeps its top 3 bits -> 7 * 255 / 7.
  EXPECT_EQ(d.Rgb(0, 31, 7)[0], 255);
  EXPECT_EQ(d.Rgb(0, 0, 0)[0], 0);
  EXPECT_EQ(d.Rgb(0, 0, 0)[2], 255);
}

TEST(GifWriterTest, FileGetsTheModeOfAnyOtherFileWritten) {
  const test_util::ScopedTempDir tmp;
  // giflib's EGifOpenFileName would create it 0600.
  const std::string gif = tmp.File("gif_writer_mode.gif");
  const std::string other = tmp.File("gif_writer_mode.txt");
  GifWriter w;
  ASSERT_TRUE(w.Open(gif, 2, 2, 10).ok());
  ASSERT_TRUE(w.Close().ok());
  std::ofstream(other) << "x";
  struct stat gs{}, os{};
  ASSERT_EQ(::stat(gif.c_str(), &gs), 0);
  ASSERT_EQ(::stat(other.c_str(), &os), 0);
  EXPECT_EQ(gs.st_mode & 0777, os.st_mode & 0777);
}

TEST(GifWriterTest, BadPathAndSizeAreErrors) {
  const test_util::ScopedTempDir tmp;
  GifWriter bad;
  Status s = bad.Open("/nonexistent-dir/x.gif", 4, 2, 10);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("/nonexistent-dir/x.gif"), std::string::npos);
  GifWriter zero;
  EXPECT_FALSE(zero.Open(tmp.File("never.gif"), 0, 2, 10).ok());
}

}  // namespace
}  // namespace ssc::env
