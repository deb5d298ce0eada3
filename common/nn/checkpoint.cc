#include "common/nn/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <system_error>

#include "common/base/log.h"

namespace ssc::nn {
namespace {

constexpr char kMagic[8] = {'S', 'S', 'C', 'C', 'K', 'P', 'T', '1'};
constexpr uint32_t kFormatVersion = 1;
constexpr size_t kHeaderBytes = 8 + 4 + 8 + 8;
// Sanity bound on any element count read from a file (a corrupt length must not allocate).
constexpr uint64_t kMaxCount = uint64_t{1} << 34;

uint64_t Fnv64(std::span<const uint8_t> bytes) {
  uint64_t h = 0xcbf29ce484222325ULL;
  for (uint8_t b : bytes) {
    h ^= b;
    h *= 0x100000001b3ULL;
  }
  return h;
}

class Writer {
 public:
  void U32(uint32_t v) { Raw(&v, 4); }
  void U64(uint64_t v) { Raw(&v, 8); }
  void I64(int64_t v) { Raw(&v, 8); }
  void F64(double v) { Raw(&v, 8); }
  void Str(const std::string& s) {
    U64(s.size());
    Raw(s.data(), s.size());
  }
  void Floats(std::span<const float> v) {
    U64(v.size());
    Raw(v.data(), v.size() * sizeof(float));
  }
  void Raw(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    out.insert(out.end(), b, b + n);
  }
  std::vector<uint8_t> out;
};

class Reader {
 public:
  explicit Reader(std::span<const uint8_t> in) : in_(in) {}
  bool U32(uint32_t* v) { return Raw(v, 4); }
  bool U64(uint64_t* v) { return Raw(v, 8); }
  bool I64(int64_t* v) { return Raw(v, 8); }
  bool F64(double* v) { return Raw(v, 8); }
  bool Str(std::string* s) {
    uint64_t n;
    if (!U64(&n) || n > in_.size() - pos_) return false;
    s->assign(reinterpret_cast<const char*>(in_.data() + pos_), n);
    pos_ += n;
    return true;
  }
  bool Floats(std::vector<float>* v) {
    uint64_t n;
    if (!U64(&n) || n > kMaxCount || n * sizeof(float) > in_.size() - pos_) return false;
    v->resize(n);
    return Raw(v->data(), n * sizeof(float));
  }
  bool Raw(void* p, size_t n) {
    if (n > in_.size() - pos_) return false;
    if (n) std::memcpy(p, in_.data() + pos_, n);
    pos_ += n;
    return true;
  }
  bool done() const { return pos_ == in_.size(); }

 private:
  std::span<const uint8_t> in_;
  size_t pos_ = 0;
};

std::string Hex(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

Status Errno(const std::string& what, const std::filesystem::path& p) {
  return Unavailable(what + " " + p.string() + ": " + std::strerror(errno));
}

}  // namespace

Checkpoint MakeCheckpoint(const ParamStore& store, const Optimizer* optimizer) {
  Checkpoint c;
  c.layout_hash = store.layout_hash();
  c.layout.assign(store.entries().begin(), store.entries().end());
  c.params = store.Snapshot();
  if (optimizer) {
    c.optimizer_kind = optimizer->Kind();
    c.optimizer_steps = optimizer->steps();
    c.optimizer_slots = optimizer->StateSlots();
  }
  return c;
}

Status RestoreCheckpoint(const Checkpoint& ckpt, ParamStore& store, Optimizer* optimizer) {
  if (ckpt.layout_hash != store.layout_hash()) {
    Status detail = store.CheckLayout(ckpt.layout);
    return InvalidArgument("checkpoint parameter layout mismatch: expected hash " + Hex(store.layout_hash()) +
                           ", got " + Hex(ckpt.layout_hash) +
                           (detail.ok() ? std::string() : " (" + detail.message() + ")"));
  }
  if (optimizer) {
    if (ckpt.optimizer_kind != optimizer->Kind())
      return InvalidArgument("checkpoint optimizer '" + ckpt.optimizer_kind + "' != '" + optimizer->Kind() + "'");
    if (ckpt.optimizer_slots.size() != optimizer->StateSlots().size())
      return InvalidArgument("checkpoint optimizer state has " + std::to_string(ckpt.optimizer_slots.size()) +
                             " floats, expected " + std::to_string(optimizer->StateSlots().size()));
  }
  // Both checks passed: the loads below cannot fail halfway.
  SSC_RETURN_IF_ERROR(store.LoadSnapshot(ckpt.params, ckpt.layout_hash));
  if (optimizer) SSC_RETURN_IF_ERROR(optimizer->LoadState(ckpt.optimizer_steps, ckpt.optimizer_slots));
  return Status::Ok();
}

std::vector<uint8_t> SerializeCheckpoint(const Checkpoint& c) {
  Writer p;
  p.U64(c.layout_hash);
  p.U64(c.layout.size());
  for (const ParamEntry& e : c.layout) {
    p.Str(e.name);
    p.U32(static_cast<uint32_t>(e.shape.rank()));
    for (int i = 0; i < e.shape.rank(); ++i) p.I64(e.shape.dim(i));
  }
  p.Floats(c.params);
  p.Str(c.optimizer_kind);
  p.I64(c.optimizer_steps);
  p.Floats(c.optimizer_slots);
  p.U64(c.counters.size());
  for (const auto& [name, v] : c.counters) {
    p.Str(name);
    p.I64(v);
  }
  p.U32(c.rng.has_value() ? 1 : 0);
  if (c.rng) {
    for (uint64_t w : c.rng->s) p.U64(w);
    p.F64(c.rng->spare);
    p.U32(c.rng->has_spare ? 1 : 0);
  }
  p.Str(c.metadata);

  Writer f;
  f.Raw(kMagic, 8);
  f.U32(kFormatVersion);
  f.U64(p.out.size());
  f.U64(Fnv64(p.out));
  f.out.insert(f.out.end(), p.out.begin(), p.out.end());
  return std::move(f.out);
}

Result<Checkpoint> ParseCheckpoint(std::span<const uint8_t> bytes) {
  if (bytes.size() < kHeaderBytes) return DataLoss("checkpoint truncated: " + std::to_string(bytes.size()) + " bytes");
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) return DataLoss("not a checkpoint (bad magic)");
  Reader h(bytes.subspan(8, kHeaderBytes - 8));
  uint32_t version;
  uint64_t size, sum;
  (void)h.U32(&version);
  (void)h.U64(&size);
  (void)h.U64(&sum);
  if (version != kFormatVersion)
    return DataLoss("checkpoint format version " + std::to_string(version) + ", expected " +
                    std::to_string(kFormatVersion));
  if (size != bytes.size() - kHeaderBytes)
    return DataLoss("checkpoint truncated: payload " + std::to_string(bytes.size() - kHeaderBytes) + " of " +
                    std::to_string(size) + " bytes");
  const auto payload = bytes.subspan(kHeaderBytes);
  if (Fnv64(payload) != sum) return DataLoss("checkpoint checksum mismatch (corrupted file)");

  const Status bad = DataLoss("checkpoint payload malformed");
  Reader r(payload);
  Checkpoint c;
  uint64_t n;
  if (!r.U64(&c.layout_hash) || !r.U64(&n) || n > kMaxCount) return bad;
  int64_t offset = 0;
  for (uint64_t i = 0; i < n; ++i) {
    ParamEntry e;
    uint32_t rank;
    if (!r.Str(&e.name) || !r.U32(&rank) || rank < 1 || rank > Shape::kMaxRank) return bad;
    int64_t d[Shape::kMaxRank] = {0, 0, 0, 0};
    for (uint32_t j = 0; j < rank; ++j)
      if (!r.I64(&d[j]) || d[j] < 0) return bad;
    switch (rank) {
      case 1: e.shape = Shape{d[0]}; break;
      case 2: e.shape = Shape{d[0], d[1]}; break;
      case 3: e.shape = Shape{d[0], d[1], d[2]}; break;
      default: e.shape = Shape{d[0], d[1], d[2], d[3]}; break;
    }
    e.offset = offset;
    offset += e.shape.size();
    c.layout.push_back(std::move(e));
  }
  if (!r.Floats(&c.params) || !r.Str(&c.optimizer_kind) || !r.I64(&c.optimizer_steps) ||
      !r.Floats(&c.optimizer_slots) || !r.U64(&n) || n > kMaxCount)
    return bad;
  for (uint64_t i = 0; i < n; ++i) {
    std::string name;
    int64_t v;
    if (!r.Str(&name) || !r.I64(&v)) return bad;
    c.counters[name] = v;
  }
  uint32_t has_rng;
  if (!r.U32(&has_rng)) return bad;
  if (has_rng) {
    Rng::State st{};
    uint32_t spare_flag;
    for (uint64_t& w : st.s)
      if (!r.U64(&w)) return bad;
    if (!r.F64(&st.spare) || !r.U32(&spare_flag)) return bad;
    st.has_spare = spare_flag != 0;
    c.rng = st;
  }
  if (!r.Str(&c.metadata) || !r.done()) return bad;
  if (static_cast<int64_t>(c.params.size()) != offset)
    return DataLoss("checkpoint holds " + std::to_string(c.params.size()) + " parameters, its layout " +
                    std::to_string(offset));
  return c;
}

Status WriteCheckpoint(const std::filesystem::path& path, const Checkpoint& ckpt) {
  const std::vector<uint8_t> bytes = SerializeCheckpoint(ckpt);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return Errno("cannot create", tmp);
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      Status s = Errno("cannot write", tmp);
      ::close(fd);
      ::unlink(tmp.c_str());
      return s;
    }
    done += static_cast<size_t>(w);
  }
  if (::fsync(fd) != 0) {
    Status s = Errno("cannot fsync", tmp);
    ::close(fd);
    ::unlink(tmp.c_str());
    return s;
  }
  if (::close(fd) != 0) return Errno("cannot close", tmp);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    Status s = Errno("cannot rename to", path);
    ::unlink(tmp.c_str());
    return s;
  }
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) return Errno("cannot open folder", dir);
  const int rc = ::fsync(dfd);
  ::close(dfd);
  if (rc != 0) return Errno("cannot fsync folder", dir);
  return Status::Ok();
}

Result<Checkpoint> ReadCheckpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFound("cannot open checkpoint " + path.string());
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Unavailable("cannot read checkpoint " + path.string());
  Result<Checkpoint> c = ParseCheckpoint(bytes);
  if (!c.ok()) return c.status().WithContext(path.string());
  return c;
}

CheckpointDir::CheckpointDir(std::filesystem::path dir, int keep) : dir_(std::move(dir)), keep_(keep) {
  SSC_CHECK_GE(keep, 1);
}

std::filesystem::path CheckpointDir::PathFor(int64_t step) const {
  char name[64];
  std::snprintf(name, sizeof(name), "ckpt-%012lld.ssc", static_cast<long long>(step));
  return dir_ / name;
}

std::vector<std::filesystem::path> CheckpointDir::List() const {
  std::vector<std::filesystem::path> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(dir_, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() == 4 + 1 + 12 + 4 && name.rfind("ckpt-", 0) == 0 && name.substr(name.size() - 4) == ".ssc")
      out.push_back(e.path());
  }
  std::sort(out.begin(), out.end());  // zero-padded numbers sort by step
  return out;
}

Result<std::filesystem::path> CheckpointDir::SetAside(const std::string& label) {
  const std::vector<std::filesystem::path> all = List();
  if (all.empty()) return std::filesystem::path();
  std::filesystem::path to = dir_ / ("earlier-" + label);
  for (int k = 2; std::filesystem::exists(to); ++k) to = dir_ / ("earlier-" + label + "-" + std::to_string(k));
  std::error_code ec;
  std::filesystem::create_directories(to, ec);
  if (ec) return Unavailable("cannot create " + to.string() + ": " + ec.message());
  for (const auto& p : all) {
    std::filesystem::rename(p, to / p.filename(), ec);
    if (ec) return Unavailable("cannot move " + p.string() + " to " + to.string() + ": " + ec.message());
  }
  return to;
}

Status CheckpointDir::Save(int64_t step, const Checkpoint& ckpt) {
  SSC_CHECK_GE(step, 0);
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) return Unavailable("cannot create checkpoint folder " + dir_.string() + ": " + ec.message());
  SSC_RETURN_IF_ERROR(WriteCheckpoint(PathFor(step), ckpt));
  std::vector<std::filesystem::path> all = List();
  for (size_t i = 0; i + static_cast<size_t>(keep_) < all.size(); ++i) std::filesystem::remove(all[i], ec);
  return Status::Ok();
}

Result<Checkpoint> CheckpointDir::LoadNewest() const {
  const std::vector<std::filesystem::path> all = List();
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    Result<Checkpoint> c = ReadCheckpoint(*it);
    if (c.ok()) return c;
    log::Warn("skipping unreadable checkpoint: {}", c.status().message());
  }
  return NotFound("no valid checkpoint in " + dir_.string());
}

}  // namespace ssc::nn
