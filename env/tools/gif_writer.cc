#include "env/tools/gif_writer.h"

#include <fcntl.h>
#include <gif_lib.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "common/base/check.h"

namespace ssc::env {
namespace {

std::string ErrorText(int code) {
  const char* text = GifErrorString(code);
  return text != nullptr ? text : "giflib error " + std::to_string(code);
}

}  // namespace

GifWriter::~GifWriter() {
  if (gif_ != nullptr) {
    int err = 0;
    EGifCloseFile(gif_, &err);
  }
}

Status GifWriter::GifError(const std::string& what) const {
  return Unavailable("gif '" + path_ + "': " + what + ": " + ErrorText(gif_->Error));
}

Status GifWriter::Open(const std::string& path, int width, int height, int delay_centiseconds) {
  SSC_CHECK(gif_ == nullptr);
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    return InvalidArgument("gif '" + path + "': bad size " + std::to_string(width) + "x" + std::to_string(height));
  }
  if (delay_centiseconds < 0 || delay_centiseconds > 65535) {
    return InvalidArgument("gif '" + path + "': frame delay must be in [0, 65535] centiseconds, got " +
                           std::to_string(delay_centiseconds));
  }
  // Opened here, not by EGifOpenFileName, which creates files with mode 0600: the GIF gets the
  // permissions of any other file the process writes (0666 less the umask).
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) return NotFound("cannot open '" + path + "' for writing: " + std::strerror(errno));
  int err = 0;
  gif_ = EGifOpenFileHandle(fd, &err);  // owns fd once it succeeds (EGifCloseFile closes it)
  if (gif_ == nullptr) {
    ::close(fd);
    return Unavailable("gif '" + path + "': " + ErrorText(err));
  }
  path_ = path;
  width_ = width;
  height_ = height;
  delay_ = delay_centiseconds;
  quantised_frames_ = 0;
  // Streaming writes cannot see the extensions to come: GIF89a must be asked for.
  EGifSetGifVersion(gif_, /*gif89=*/true);
  if (EGifPutScreenDesc(gif_, width, height, /*ColorRes=*/8, /*BackGround=*/0, /*ColorMap=*/nullptr) == GIF_ERROR) {
    return GifError("screen descriptor");
  }
  // NETSCAPE2.0 application extension: loop count 0, i.e. forever.
  const GifByteType loop[3] = {1, 0, 0};
  if (EGifPutExtensionLeader(gif_, APPLICATION_EXT_FUNC_CODE) == GIF_ERROR ||
      EGifPutExtensionBlock(gif_, 11, "NETSCAPE2.0") == GIF_ERROR || EGifPutExtensionBlock(gif_, 3, loop) == GIF_ERROR ||
      EGifPutExtensionTrailer(gif_) == GIF_ERROR) {
    return GifError("loop extension");
  }
  return Status::Ok();
}

Status GifWriter::AddFrame(std::span<const uint8_t> rgb) {
  SSC_CHECK(gif_ != nullptr);
  SSC_CHECK_EQ(rgb.size(), static_cast<size_t>(width_) * height_ * 3);
  const size_t n = static_cast<size_t>(width_) * height_;
  std::unordered_map<uint32_t, uint8_t> index;
  std::vector<uint32_t> palette;
  std::vector<GifPixelType> pixels(n);
  bool exact = true;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t key = rgb[3 * i] << 16 | rgb[3 * i + 1] << 8 | rgb[3 * i + 2];
    auto it = index.find(key);
    if (it == index.end()) {
      if (palette.size() == 256) {
        exact = false;
        break;
      }
      it = index.emplace(key, static_cast<uint8_t>(palette.size())).first;
      palette.push_back(key);
    }
    pixels[i] = it->second;
  }
  if (!exact) {  // RGB 3-3-2
    ++quantised_frames_;
    palette.resize(256);
    for (int i = 0; i < 256; ++i) {
      const uint32_t r = (i >> 5) * 255 / 7, g = ((i >> 2) & 7) * 255 / 7, bl = (i & 3) * 255 / 3;
      palette[i] = r << 16 | g << 8 | bl;
    }
    for (size_t i = 0; i < n; ++i) {
      pixels[i] = static_cast<GifPixelType>((rgb[3 * i] >> 5) << 5 | (rgb[3 * i + 1] >> 5) << 2 | rgb[3 * i + 2] >> 6);
    }
  }
  // A colour table has 2^k entries (k >= 1); the ones past the palette stay black.
  const int table_size = 1 << GifBitSize(static_cast<int>(palette.size()));
  std::vector<GifColorType> colours(static_cast<size_t>(table_size), GifColorType{0, 0, 0});
  for (size_t i = 0; i < palette.size(); ++i) {
    colours[i] = {static_cast<GifByteType>(palette[i] >> 16), static_cast<GifByteType>(palette[i] >> 8),
                  static_cast<GifByteType>(palette[i])};
  }
  ColorMapObject* map = GifMakeMapObject(table_size, colours.data());
  SSC_CHECK(map != nullptr);  // only fails for a size that is not a power of two, or out of memory

  // Graphic control extension: the frame delay, no transparency.
  GraphicsControlBlock gcb{};
  gcb.DisposalMode = DISPOSAL_UNSPECIFIED;
  gcb.DelayTime = delay_;
  gcb.TransparentColor = NO_TRANSPARENT_COLOR;
  GifByteType gcb_bytes[4];
  const size_t gcb_len = EGifGCBToExtension(&gcb, gcb_bytes);
  bool ok = EGifPutExtension(gif_, GRAPHICS_EXT_FUNC_CODE, static_cast<int>(gcb_len), gcb_bytes) != GIF_ERROR;
  // EGifPutImageDesc copies the colour map.
  ok = ok && EGifPutImageDesc(gif_, 0, 0, width_, height_, /*GifInterlace=*/false, map) != GIF_ERROR;
  GifFreeMapObject(map);
  for (int y = 0; ok && y < height_; ++y) {
    ok = EGifPutLine(gif_, pixels.data() + static_cast<size_t>(y) * width_, width_) != GIF_ERROR;
  }
  if (!ok) return GifError("frame");
  return Status::Ok();
}

Status GifWriter::Close() {
  if (gif_ == nullptr) return Status::Ok();
  int err = 0;
  // EGifCloseFile writes the trailer and frees gif_ whether or not it succeeds.
  const bool ok = EGifCloseFile(gif_, &err) != GIF_ERROR;
  gif_ = nullptr;
  if (!ok) return Unavailable("gif '" + path_ + "': close: " + ErrorText(err));
  return Status::Ok();
}

}  // namespace ssc::env
