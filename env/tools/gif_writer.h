// A small animated-GIF (GIF89a) writer for the viewer: RGB frames, one local colour table per
// frame with the frame's exact colours (env frames hold a few dozen colours at most; a frame
// with more than 256 is quantised to RGB 3-3-2 and counted in quantised_frames()), LZW with
// 9-bit codes only (the dictionary is cleared before codes would widen, so every decoder reads
// it the same way), looping forever.
#pragma once

#include <cstdint>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "common/base/status.h"

namespace ssc::env {

class GifWriter {
 public:
  GifWriter() = default;
  ~GifWriter();
  GifWriter(const GifWriter&) = delete;
  GifWriter& operator=(const GifWriter&) = delete;

  Status Open(const std::string& path, int width, int height, int delay_centiseconds);
  // rgb: height * width * 3 bytes, row-major.
  Status AddFrame(std::span<const uint8_t> rgb);
  Status Close();
  int quantised_frames() const { return quantised_frames_; }

 private:
  std::FILE* f_ = nullptr;
  std::string path_;
  int width_ = 0, height_ = 0, delay_ = 10;
  int quantised_frames_ = 0;
};

// The LZW code stream of one image (min code size 8), exposed for tests: sub-blocks not
// included, bits packed LSB first.
std::vector<uint8_t> GifLzwEncode(std::span<const uint8_t> indices);
// Decodes such a stream (for tests); returns false on a malformed stream.
bool GifLzwDecode(std::span<const uint8_t> bytes, std::vector<uint8_t>& indices);

}  // namespace ssc::env
