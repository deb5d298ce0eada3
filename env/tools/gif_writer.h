// A small animated-GIF (GIF89a) writer for the viewer, over giflib: RGB frames, one local
// colour table per frame with the frame's exact colours (env frames hold a few dozen colours at
// most; a frame with more than 256 is quantised to RGB 3-3-2 and counted in
// quantised_frames()), looping forever (NETSCAPE2.0 extension).
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "common/base/status.h"

struct GifFileType;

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
  // Writes the trailer and closes the file; a second Close (or one without Open) is a no-op.
  Status Close();
  int quantised_frames() const { return quantised_frames_; }

 private:
  // The error of the last giflib call, naming the file.
  Status GifError(const std::string& what) const;

  GifFileType* gif_ = nullptr;
  std::string path_;
  int width_ = 0, height_ = 0, delay_ = 10;
  int quantised_frames_ = 0;
};

}  // namespace ssc::env
