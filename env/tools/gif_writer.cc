#include "env/tools/gif_writer.h"

#include <algorithm>
#include <unordered_map>

#include "common/base/check.h"

namespace ssc::env {
namespace {

constexpr int kMinCodeSize = 8;
constexpr int kClear = 256;
constexpr int kEoi = 257;
constexpr int kFirstFree = 258;
constexpr int kCodeBits = 9;
// The last code the encoder may assign before it clears: the decoder, one entry behind, then
// stays below 512 and never widens its codes.
constexpr int kLastCode = 510;

class BitWriter {
 public:
  explicit BitWriter(std::vector<uint8_t>& out) : out_(out) {}
  void Write(int code, int bits) {
    acc_ |= static_cast<uint32_t>(code) << n_;
    n_ += bits;
    while (n_ >= 8) {
      out_.push_back(static_cast<uint8_t>(acc_ & 0xff));
      acc_ >>= 8;
      n_ -= 8;
    }
  }
  void Flush() {
    if (n_ > 0) out_.push_back(static_cast<uint8_t>(acc_ & 0xff));
    acc_ = 0;
    n_ = 0;
  }

 private:
  std::vector<uint8_t>& out_;
  uint32_t acc_ = 0;
  int n_ = 0;
};

void Put16(std::vector<uint8_t>& b, int v) {
  b.push_back(static_cast<uint8_t>(v & 0xff));
  b.push_back(static_cast<uint8_t>((v >> 8) & 0xff));
}

}  // namespace

std::vector<uint8_t> GifLzwEncode(std::span<const uint8_t> indices) {
  std::vector<uint8_t> out;
  BitWriter bw(out);
  // dict[prefix * 256 + byte] = code, 0 = absent (no code is 0 as a composite entry).
  std::vector<int16_t> dict(512 * 256, 0);
  int next = kFirstFree;
  bw.Write(kClear, kCodeBits);
  int cur = -1;
  for (uint8_t px : indices) {
    if (cur < 0) {
      cur = px;
      continue;
    }
    const int key = cur * 256 + px;
    if (dict[key] != 0) {
      cur = dict[key];
      continue;
    }
    bw.Write(cur, kCodeBits);
    if (next <= kLastCode) {
      dict[key] = static_cast<int16_t>(next++);
    } else {
      bw.Write(kClear, kCodeBits);
      std::fill(dict.begin(), dict.end(), 0);
      next = kFirstFree;
    }
    cur = px;
  }
  if (cur >= 0) bw.Write(cur, kCodeBits);
  bw.Write(kEoi, kCodeBits);
  bw.Flush();
  return out;
}

bool GifLzwDecode(std::span<const uint8_t> bytes, std::vector<uint8_t>& indices) {
  indices.clear();
  std::vector<std::vector<uint8_t>> table;
  auto reset = [&] {
    table.assign(kFirstFree, {});
    for (int i = 0; i < 256; ++i) table[i] = {static_cast<uint8_t>(i)};
  };
  reset();
  int bits = kCodeBits;
  size_t bitpos = 0;
  int prev = -1;
  while (bitpos + bits <= bytes.size() * 8) {
    int code = 0;
    for (int b = 0; b < bits; ++b, ++bitpos) code |= ((bytes[bitpos / 8] >> (bitpos % 8)) & 1) << b;
    if (code == kClear) {
      reset();
      bits = kCodeBits;
      prev = -1;
      continue;
    }
    if (code == kEoi) return true;
    std::vector<uint8_t> entry;
    if (code < static_cast<int>(table.size()) && (code < 256 || code >= kFirstFree)) {
      entry = table[code];
    } else if (code == static_cast<int>(table.size()) && prev >= 0) {
      entry = table[prev];
      entry.push_back(table[prev][0]);
    } else {
      return false;
    }
    indices.insert(indices.end(), entry.begin(), entry.end());
    if (prev >= 0 && table.size() < 4096) {
      std::vector<uint8_t> added = table[prev];
      added.push_back(entry[0]);
      table.push_back(std::move(added));
      if (static_cast<int>(table.size()) >= (1 << bits) && bits < 12) ++bits;
    }
    prev = code;
  }
  return false;  // no end-of-information code
}

GifWriter::~GifWriter() {
  if (f_ != nullptr) std::fclose(f_);
}

Status GifWriter::Open(const std::string& path, int width, int height, int delay_centiseconds) {
  SSC_CHECK(f_ == nullptr);
  if (width <= 0 || height <= 0 || width > 65535 || height > 65535) {
    return InvalidArgument("gif '" + path + "': bad size " + std::to_string(width) + "x" + std::to_string(height));
  }
  f_ = std::fopen(path.c_str(), "wb");
  if (f_ == nullptr) return NotFound("cannot open '" + path + "' for writing");
  path_ = path;
  width_ = width;
  height_ = height;
  delay_ = delay_centiseconds;
  std::vector<uint8_t> b = {'G', 'I', 'F', '8', '9', 'a'};
  Put16(b, width);
  Put16(b, height);
  b.push_back(0x00);  // no global colour table
  b.push_back(0);     // background
  b.push_back(0);     // aspect
  // NETSCAPE2.0: loop forever.
  const uint8_t loop[] = {0x21, 0xFF, 0x0B, 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0', 0x03, 0x01, 0, 0, 0};
  b.insert(b.end(), std::begin(loop), std::end(loop));
  if (std::fwrite(b.data(), 1, b.size(), f_) != b.size()) return Unavailable("write failed: " + path_);
  return Status::Ok();
}

Status GifWriter::AddFrame(std::span<const uint8_t> rgb) {
  SSC_CHECK(f_ != nullptr);
  SSC_CHECK_EQ(rgb.size(), static_cast<size_t>(width_) * height_ * 3);
  const size_t n = static_cast<size_t>(width_) * height_;
  std::unordered_map<uint32_t, uint8_t> index;
  std::vector<uint32_t> palette;
  std::vector<uint8_t> pixels(n);
  bool exact = true;
  for (size_t i = 0; i < n && exact; ++i) {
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
    for (size_t i = 0; i < n; ++i)
      pixels[i] = static_cast<uint8_t>((rgb[3 * i] >> 5) << 5 | (rgb[3 * i + 1] >> 5) << 2 | rgb[3 * i + 2] >> 6);
  }
  std::vector<uint8_t> b;
  // Graphic control extension: delay, no transparency.
  b.insert(b.end(), {0x21, 0xF9, 0x04, 0x00});
  Put16(b, delay_);
  b.insert(b.end(), {0x00, 0x00});
  // Image descriptor with a local colour table of 256 entries (size field 7).
  b.push_back(0x2C);
  Put16(b, 0);
  Put16(b, 0);
  Put16(b, width_);
  Put16(b, height_);
  b.push_back(0x80 | 0x07);
  for (int i = 0; i < 256; ++i) {
    const uint32_t c = i < static_cast<int>(palette.size()) ? palette[i] : 0;
    b.push_back(static_cast<uint8_t>(c >> 16));
    b.push_back(static_cast<uint8_t>(c >> 8));
    b.push_back(static_cast<uint8_t>(c));
  }
  b.push_back(kMinCodeSize);
  const std::vector<uint8_t> lzw = GifLzwEncode(pixels);
  for (size_t off = 0; off < lzw.size(); off += 255) {
    const size_t len = std::min<size_t>(255, lzw.size() - off);
    b.push_back(static_cast<uint8_t>(len));
    b.insert(b.end(), lzw.begin() + off, lzw.begin() + off + len);
  }
  b.push_back(0);  // block terminator
  if (std::fwrite(b.data(), 1, b.size(), f_) != b.size()) return Unavailable("write failed: " + path_);
  return Status::Ok();
}

Status GifWriter::Close() {
  if (f_ == nullptr) return Status::Ok();
  const uint8_t trailer = 0x3B;
  const bool ok = std::fwrite(&trailer, 1, 1, f_) == 1;
  const bool closed = std::fclose(f_) == 0;
  f_ = nullptr;
  if (!ok || !closed) return Unavailable("write failed: " + path_);
  return Status::Ok();
}

}  // namespace ssc::env
