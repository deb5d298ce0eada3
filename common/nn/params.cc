#include "common/nn/params.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace ssc::nn {
namespace {

constexpr uint64_t kFnvOffset = 0xcbf29ce484222325ULL;
constexpr uint64_t kFnvPrime = 0x100000001b3ULL;

void FnvBytes(uint64_t& h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnvPrime;
  }
}
void FnvU64(uint64_t& h, uint64_t v) {
  unsigned char b[8];
  for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));  // little-endian
  FnvBytes(h, b, 8);
}

std::string Hex(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

uint64_t LayoutHash(std::span<const ParamEntry> entries) {
  uint64_t h = kFnvOffset;
  for (const ParamEntry& e : entries) {
    FnvU64(h, e.name.size());
    FnvBytes(h, e.name.data(), e.name.size());
    FnvU64(h, static_cast<uint64_t>(e.shape.rank()));
    for (int i = 0; i < e.shape.rank(); ++i) FnvU64(h, static_cast<uint64_t>(e.shape.dim(i)));
  }
  return h;
}

int ParamStore::Add(std::string name, const Shape& shape, Init init) {
  SSC_CHECK_MSG(!name.empty(), "parameter name is empty");
  SSC_CHECK_MSG(Find(name) < 0, "duplicate parameter name " + name);
  SSC_CHECK_GE(shape.rank(), 1);
  if (init.kind == Init::Kind::kLstmBias)
    SSC_CHECK_MSG(shape.rank() == 1 && shape.dim(0) % 4 == 0, "LSTM bias must be [4H]: " + name);
  ParamEntry e;
  e.name = std::move(name);
  e.shape = shape;
  e.offset = static_cast<int64_t>(values_.size());
  e.init = init;
  values_.resize(values_.size() + static_cast<size_t>(shape.size()), 0.f);
  grads_.resize(values_.size(), 0.f);
  entries_.push_back(std::move(e));
  return static_cast<int>(entries_.size() - 1);
}

void ParamStore::Initialize(uint64_t seed) {
  Rng rng(seed);
  for (const ParamEntry& e : entries_) {
    float* p = values_.data() + e.offset;
    const int64_t n = e.shape.size();
    const double fan_out = static_cast<double>(e.shape.last());
    const double fan_in = static_cast<double>(n) / std::max(1.0, fan_out);
    switch (e.init.kind) {
      case Init::Kind::kZeros:
        std::fill_n(p, n, 0.f);
        break;
      case Init::Kind::kConstant:
        std::fill_n(p, n, e.init.value);
        break;
      case Init::Kind::kUniformFanIn: {
        const double a = e.init.value / std::sqrt(std::max(1.0, fan_in));
        for (int64_t i = 0; i < n; ++i) p[i] = static_cast<float>(rng.Uniform(-a, a));
        break;
      }
      case Init::Kind::kGlorotUniform: {
        const double a = e.init.value * std::sqrt(6.0 / std::max(1.0, fan_in + fan_out));
        for (int64_t i = 0; i < n; ++i) p[i] = static_cast<float>(rng.Uniform(-a, a));
        break;
      }
      case Init::Kind::kNormal:
        for (int64_t i = 0; i < n; ++i) p[i] = static_cast<float>(e.init.value * rng.Normal());
        break;
      case Init::Kind::kLstmBias: {
        const int64_t h = n / 4;
        std::fill_n(p, n, 0.f);
        std::fill_n(p + h, h, e.init.value);  // forget gate block (i, f, g, o)
        break;
      }
    }
  }
}

int ParamStore::Find(std::string_view name) const {
  for (size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].name == name) return static_cast<int>(i);
  return -1;
}

void ParamStore::ZeroGrad() { std::fill(grads_.begin(), grads_.end(), 0.f); }

std::string ParamStore::LayoutString() const {
  std::ostringstream os;
  for (const ParamEntry& e : entries_) os << e.name << " " << e.shape.ToString() << "\n";
  return os.str();
}

Status ParamStore::LoadSnapshot(std::span<const float> values, uint64_t hash) {
  if (hash != layout_hash())
    return InvalidArgument("parameter layout mismatch: expected hash " + Hex(layout_hash()) + ", got " +
                           Hex(hash));
  if (values.size() != values_.size())
    return InvalidArgument("parameter snapshot size mismatch: expected " + std::to_string(values_.size()) +
                           " floats, got " + std::to_string(values.size()));
  std::memcpy(values_.data(), values.data(), values.size() * sizeof(float));
  return Status::Ok();
}

Status ParamStore::CheckLayout(std::span<const ParamEntry> other) const {
  const size_t n = std::min(other.size(), entries_.size());
  for (size_t i = 0; i < n; ++i) {
    const ParamEntry& a = entries_[i];
    const ParamEntry& b = other[i];
    if (a.name != b.name || a.shape != b.shape)
      return InvalidArgument("parameter layout mismatch at entry " + std::to_string(i) + ": expected " + a.name +
                             " " + a.shape.ToString() + ", got " + b.name + " " + b.shape.ToString());
  }
  if (other.size() != entries_.size())
    return InvalidArgument("parameter layout mismatch: expected " + std::to_string(entries_.size()) +
                           " entries, got " + std::to_string(other.size()) + " (first " + std::to_string(n) +
                           " agree)");
  return Status::Ok();
}

}  // namespace ssc::nn
