#include "common/dds/trajectory_sertype.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <optional>
#include <type_traits>
#include <vector>

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_keyhash.h>
#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/heap.h>
#include <dds/ddsrt/md5.h>

#include "common/dds/cdr_view.h"
#include "common/dds/trajectory_sample.h"

namespace ssc::dds {
namespace {

constexpr uint32_t kHeader = 4;  // encapsulation: 0x0001 (CDR_LE), options 0
constexpr uint32_t kPad = 8;     // zero bytes after every owned piece: Cyclone asks for
                                 // fragment lengths rounded up to a multiple of 4
constexpr uint32_t kXcdr1 = 1;

const dds_topic_descriptor_t& Desc() { return ssc_idl_Trajectory_desc; }

struct TrajectorySertype : ddsi_sertype {};

// One sample. Its bytes [0, size) are head, then mid, then tail. A contiguous sample (received,
// or copied by dds_write) is all head; a gathered one points mid at the writer's observations.
struct TrajectorySerdata : ddsi_serdata {
  uint32_t key = 0;   // actor_id
  uint32_t size = 0;  // serialized bytes, header included
  bool gathered = false;
  std::unique_ptr<uint8_t[]> head, tail;  // each followed by kPad zero bytes
  uint32_t head_len = 0, tail_len = 0;
  const uint8_t* mid = nullptr;
  uint32_t mid_len = 0;
  bool mid_padded = false;  // mid is the whole sample, followed by kPad zero bytes
  std::shared_ptr<const void> keep;  // owns mid
};

TrajectorySerdata* Cast(ddsi_serdata* d) { return static_cast<TrajectorySerdata*>(d); }
const TrajectorySerdata* Cast(const ddsi_serdata* d) { return static_cast<const TrajectorySerdata*>(d); }

uint32_t HashKey(uint32_t k) {  // murmur3 finaliser
  k ^= k >> 16;
  k *= 0x85ebca6bu;
  k ^= k >> 13;
  k *= 0xc2b2ae35u;
  return k ^ (k >> 16);
}

TrajectorySerdata* NewSerdata(const ddsi_sertype* type, ddsi_serdata_kind kind, uint32_t key) {
  auto* d = new TrajectorySerdata;
  ddsi_serdata_init(d, type, kind);
  d->key = key;
  d->hash = HashKey(key) ^ type->serdata_basehash;
  return d;
}

std::unique_ptr<uint8_t[]> Owned(uint32_t n) {
  std::unique_ptr<uint8_t[]> p(new uint8_t[size_t(n) + kPad]);
  std::memset(p.get() + n, 0, kPad);
  return p;
}

// actor_id is the first field, right after the encapsulation header, in either byte order.
uint32_t KeyFromCdr(const uint8_t* p, size_t n) {
  if (n < kHeader + 4) return 0;
  uint32_t v;
  std::memcpy(&v, p + kHeader, 4);
  const bool big_endian = (p[1] & 1) == 0;  // 0x0000 CDR_BE, 0x0006 CDR2_BE; odd ids are LE
  return big_endian ? __builtin_bswap32(v) : v;
}

// A key-only sample: the header and actor_id, as Cyclone serializes a key.
void SetKeyBytes(TrajectorySerdata* d) {
  d->head = Owned(kHeader + 4);
  const uint8_t hdr[kHeader] = {0x00, 0x01, 0x00, 0x00};
  std::memcpy(d->head.get(), hdr, kHeader);
  std::memcpy(d->head.get() + kHeader, &d->key, 4);
  d->head_len = d->size = kHeader + 4;
}

// Copies bytes [off, off + n) of the sample; past its end, zeros.
void CopyOut(const TrajectorySerdata& d, size_t off, size_t n, uint8_t* out) {
  const std::pair<const uint8_t*, uint32_t> pieces[3] = {{d.head.get(), d.head_len}, {d.mid, d.mid_len},
                                                         {d.tail.get(), d.tail_len}};
  size_t start = 0;
  for (const auto& [p, len] : pieces) {
    const size_t end = start + len;
    if (n > 0 && off < end) {
      const size_t k = std::min(end - off, n);
      std::memcpy(out, p + (off - start), k);
      out += k;
      off += k;
      n -= k;
    }
    start = end;
  }
  if (n > 0) std::memset(out, 0, n);
}

// Little-endian plain CDR (XCDR1: alignment min(size, 8), counted from after the header).
class CdrOut {
 public:
  explicit CdrOut(size_t stream_pos) : pos_(stream_pos) {}
  template <class T>
  void Put(T v) {
    static_assert(std::is_arithmetic_v<T>);
    Align(sizeof(T));
    Append(&v, sizeof v);
  }
  template <class Seq>
  void PutSeq(const Seq& s) {
    PutLength(s);
    if (s._length > 0) Append(s._buffer, size_t(s._length) * sizeof(SeqElement<Seq>));
  }
  // The length of a sequence and the alignment of its first element (its bytes come next).
  template <class Seq>
  void PutLength(const Seq& s) {
    Put<uint32_t>(s._length);
    if (s._length > 0) Align(sizeof(SeqElement<Seq>));
  }
  const std::vector<uint8_t>& bytes() const { return buf_; }

 private:
  void Align(size_t a) {
    a = std::min<size_t>(a, 8);
    while (pos_ % a != 0) {
      buf_.push_back(0);
      ++pos_;
    }
  }
  void Append(const void* p, size_t n) {
    const auto* b = static_cast<const uint8_t*>(p);
    buf_.insert(buf_.end(), b, b + n);
    pos_ += n;
  }
  std::vector<uint8_t> buf_;
  size_t pos_;
};

// ---- serdata ops ----

bool EqKey(const ddsi_serdata* a, const ddsi_serdata* b) { return Cast(a)->key == Cast(b)->key; }

uint32_t GetSize(const ddsi_serdata* d) { return Cast(d)->size; }

ddsi_serdata* FromSer(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain, size_t size) {
  auto* d = NewSerdata(type, kind, 0);
  d->size = d->head_len = static_cast<uint32_t>(size);
  d->head = Owned(d->head_len);
  uint8_t* buf = d->head.get();
  uint32_t off = 0;
  // Fragments arrive in order and may overlap; each adds the bytes past what we have.
  for (const nn_rdata* f = fragchain; f != nullptr && off < size; f = f->nextfrag) {
    const uint32_t end = std::min<uint32_t>(f->maxp1, static_cast<uint32_t>(size));
    if (end > off && f->min <= off) {
      const unsigned char* payload = NN_RMSG_PAYLOADOFF(f->rmsg, NN_RDATA_PAYLOAD_OFF(f));
      std::memcpy(buf + off, payload + (off - f->min), end - off);
      off = end;
    }
  }
  if (off < size) std::memset(buf + off, 0, size - off);  // not covered: the reader's parser rejects it
  d->key = KeyFromCdr(buf, size);
  d->hash = HashKey(d->key) ^ type->serdata_basehash;
  return d;
}

ddsi_serdata* FromSerIov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                         const ddsrt_iovec_t* iov, size_t size) {
  auto* d = NewSerdata(type, kind, 0);
  d->size = d->head_len = static_cast<uint32_t>(size);
  d->head = Owned(d->head_len);
  size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const size_t k = std::min<size_t>(iov[i].iov_len, size - off);
    std::memcpy(d->head.get() + off, iov[i].iov_base, k);
    off += k;
  }
  if (off < size) std::memset(d->head.get() + off, 0, size - off);
  d->key = KeyFromCdr(d->head.get(), size);
  d->hash = HashKey(d->key) ^ type->serdata_basehash;
  return d;
}

// The key hash of a 4-byte key is the key in big-endian order, zero-padded.
ddsi_serdata* FromKeyhash(const ddsi_sertype* type, const ddsi_keyhash* kh) {
  uint32_t be;
  std::memcpy(&be, kh->value, 4);
  auto* d = NewSerdata(type, SDK_KEY, __builtin_bswap32(be));
  SetKeyBytes(d);
  return d;
}

ddsi_serdata* FromSample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  const auto& msg = *static_cast<const Trajectory*>(sample);
  auto* d = NewSerdata(type, kind, msg.actor_id);
  if (kind != SDK_DATA) {
    SetKeyBytes(d);
    return d;
  }
  // The generated marshalling ops, as the default sertype would: the copying path.
  dds_ostream_t os;
  dds_ostream_init(&os, 0, kXcdr1);
  dds_stream_write(&os, static_cast<const char*>(sample), Desc().m_ops);
  d->size = d->head_len = kHeader + os.m_index;
  d->head = Owned(d->head_len);
  const uint8_t hdr[kHeader] = {0x00, 0x01, 0x00, 0x00};
  std::memcpy(d->head.get(), hdr, kHeader);
  if (os.m_index > 0) std::memcpy(d->head.get() + kHeader, os.m_buffer, os.m_index);
  dds_ostream_fini(&os);
  return d;
}

void ToSer(const ddsi_serdata* d, size_t off, size_t sz, void* buf) { CopyOut(*Cast(d), off, sz, static_cast<uint8_t*>(buf)); }

// Points `ref` at bytes [off, off + sz): in place when one piece holds them (an owned piece may
// be read kPad bytes past its end when it is the last), else in a temporary copy.
ddsi_serdata* ToSerRef(const ddsi_serdata* dcmn, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  const TrajectorySerdata& d = *Cast(dcmn);
  const uint8_t* at = nullptr;
  const size_t mid_start = d.head_len, tail_start = size_t(d.head_len) + d.mid_len;
  const bool head_last = d.mid_len == 0 && d.tail_len == 0;
  if (off + sz <= d.head_len + (head_last ? kPad : 0)) {
    at = d.head.get() + off;
  } else if (off >= mid_start && off + sz <= tail_start + (d.mid_padded ? kPad : 0) && d.mid_len > 0) {
    at = d.mid + (off - mid_start);
  } else if (off >= tail_start && d.tail_len > 0 && off + sz <= tail_start + d.tail_len + kPad) {
    at = d.tail.get() + (off - tail_start);
  }
  if (at == nullptr) {
    auto* tmp = static_cast<uint8_t*>(ddsrt_malloc(std::max<size_t>(sz, 1)));
    CopyOut(d, off, sz, tmp);
    at = tmp;
  }
  ref->iov_base = const_cast<uint8_t*>(at);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(dcmn);
}

bool Within(const void* p, const uint8_t* base, size_t n) {
  const auto* q = static_cast<const uint8_t*>(p);
  return base != nullptr && q >= base && q < base + n;
}

void ToSerUnref(ddsi_serdata* dcmn, const ddsrt_iovec_t* ref) {
  const TrajectorySerdata& d = *Cast(dcmn);
  const bool in_place = Within(ref->iov_base, d.head.get(), size_t(d.head_len) + kPad) ||
                        Within(ref->iov_base, d.mid, size_t(d.mid_len) + (d.mid_padded ? kPad : 0)) ||
                        Within(ref->iov_base, d.tail.get(), size_t(d.tail_len) + kPad);
  if (!in_place) ddsrt_free(ref->iov_base);
  ddsi_serdata_unref(dcmn);
}

bool ToSample(const ddsi_serdata* dcmn, void* sample, void** bufptr, void* buflim) {
  (void)buflim;
  if (bufptr != nullptr) return false;  // no caller-provided buffers for this type
  const TrajectorySerdata& d = *Cast(dcmn);
  auto& msg = *static_cast<Trajectory*>(sample);
  if (d.kind != SDK_DATA) {
    msg.actor_id = d.key;
    return true;
  }
  std::vector<uint8_t> joined;
  const uint8_t* bytes = d.head.get();
  if (d.gathered) {
    joined.resize(d.size);
    CopyOut(d, 0, d.size, joined.data());
    bytes = joined.data();
  }
  // The generated ops trust their input: check bounds, encoding and booleans first.
  Trajectory view;
  if (!ParseTrajectoryCdr(bytes, d.size, &view).ok() || (bytes[1] != 0x01)) return false;
  dds_istream_t is;
  dds_istream_init(&is, d.size - kHeader, bytes + kHeader, kXcdr1);
  dds_stream_read(&is, static_cast<char*>(sample), Desc().m_ops);
  dds_istream_fini(&is);
  return true;
}

ddsi_serdata* ToUntyped(const ddsi_serdata* dcmn) {
  const TrajectorySerdata& d = *Cast(dcmn);
  auto* u = NewSerdata(d.type, SDK_KEY, d.key);
  u->hash = d.hash;
  SetKeyBytes(u);
  u->type = nullptr;  // untyped: a key detached from its type (Cyclone's convention)
  return u;
}

bool UntypedToSample(const ddsi_sertype*, const ddsi_serdata* d, void* sample, void** bufptr, void*) {
  if (bufptr != nullptr) return false;
  static_cast<Trajectory*>(sample)->actor_id = Cast(d)->key;
  return true;
}

void Free(ddsi_serdata* d) { delete Cast(d); }

size_t Print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t size) {
  const int n = std::snprintf(buf, size, "trajectory{actor_id=%u, %u bytes%s}", Cast(d)->key, Cast(d)->size,
                              Cast(d)->gathered ? ", gathered" : "");
  return n < 0 ? 0 : std::min(size_t(n), size > 0 ? size - 1 : 0);
}

void GetKeyhash(const ddsi_serdata* d, ddsi_keyhash* buf, bool force_md5) {
  const uint32_t be = __builtin_bswap32(Cast(d)->key);
  std::memset(buf->value, 0, sizeof buf->value);
  if (!force_md5) {
    std::memcpy(buf->value, &be, 4);
    return;
  }
  ddsrt_md5_state_t st;
  ddsrt_md5_init(&st);
  ddsrt_md5_append(&st, reinterpret_cast<const ddsrt_md5_byte_t*>(&be), 4);
  ddsrt_md5_finish(&st, buf->value);
}

const ddsi_serdata_ops kSerdataOps = {
    .eqkey = EqKey,
    .get_size = GetSize,
    .from_ser = FromSer,
    .from_ser_iov = FromSerIov,
    .from_keyhash = FromKeyhash,
    .from_sample = FromSample,
    .to_ser = ToSer,
    .to_ser_ref = ToSerRef,
    .to_ser_unref = ToSerUnref,
    .to_sample = ToSample,
    .to_untyped = ToUntyped,
    .untyped_to_sample = UntypedToSample,
    .free = Free,
    .print = Print,
    .get_keyhash = GetKeyhash,
#ifdef DDS_HAS_SHM
    .get_sample_size = nullptr,  // no shared-memory transport for this type
    .from_iox_buffer = nullptr,
#endif
};

// ---- sertype ops (sample memory: the generated type's layout and free ops) ----

void FreeSertype(ddsi_sertype* tp) {
  ddsi_sertype_fini(tp);
  delete static_cast<TrajectorySertype*>(tp);
}

void ZeroSamples(const ddsi_sertype*, void* samples, size_t count) { std::memset(samples, 0, Desc().m_size * count); }

void ReallocSamples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  const size_t sz = Desc().m_size;
  char* p = oldcount == count ? static_cast<char*>(old) : static_cast<char*>(dds_realloc(old, sz * count));
  if (p != nullptr && count > oldcount) std::memset(p + sz * oldcount, 0, sz * (count - oldcount));
  if (ptrs != nullptr) {
    for (size_t i = 0; i < count; ++i) ptrs[i] = p + i * sz;
  }
}

void FreeSamples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  if (count == 0) return;
  void* first = ptrs[0];
  if (op & DDS_FREE_CONTENTS_BIT) {
    for (size_t i = 0; i < count; ++i) dds_stream_free_sample(ptrs[i], Desc().m_ops);
  }
  if (op & DDS_FREE_ALL_BIT) dds_free(first);
}

bool EqualSertype(const ddsi_sertype*, const ddsi_sertype*) { return true; }  // one type, one set of ops
uint32_t HashSertype(const ddsi_sertype*) { return 0x7a3c5e11u; }

const ddsi_sertype_ops kSertypeOps = {
    .version = ddsi_sertype_v0,
    .arg = nullptr,
    .free = FreeSertype,
    .zero_samples = ZeroSamples,
    .realloc_samples = ReallocSamples,
    .free_samples = FreeSamples,
    .equal = EqualSertype,
    .hash = HashSertype,
    .type_id = nullptr,
    .type_map = nullptr,
    .type_info = nullptr,
    .derive_sertype = nullptr,
    .get_serialized_size = nullptr,
    .serialize_into = nullptr,
};

}  // namespace

ddsi_sertype* NewTrajectorySertype() {
  auto* tp = new TrajectorySertype;
  ddsi_sertype_init(tp, Desc().m_typename, &kSertypeOps, &kSerdataOps, /*topickind_no_key=*/false);
  return tp;
}

ddsi_serdata* NewGatheredTrajectory(const ddsi_sertype* type, const Trajectory& msg, std::shared_ptr<const void> keep,
                                    size_t room_before, size_t room_after) {
  auto* d = NewSerdata(type, SDK_DATA, msg.actor_id);
  d->gathered = true;
  d->keep = std::move(keep);
  // Head: the fields up to the observations' length; tail: the fields after the observations,
  // aligned as their stream position requires.
  CdrOut head(0);
  std::optional<CdrOut> tail;
  const uint32_t obs_len = msg.observations._length;
  (void)VisitTrajectoryFields(msg, [&](const auto& field, const char*) {
    using Field = std::remove_cvref_t<decltype(field)>;
    if constexpr (kIsSequence<Field>) {
      if (static_cast<const void*>(&field) == &msg.observations) {
        head.PutLength(field);
        tail.emplace(head.bytes().size() + obs_len);
      } else {
        tail->PutSeq(field);
      }
    } else {
      (tail ? *tail : head).Put(field);
    }
    return Status::Ok();
  });
  const uint32_t head_len = kHeader + static_cast<uint32_t>(head.bytes().size());
  const uint32_t tail_len = static_cast<uint32_t>(tail->bytes().size());
  const uint8_t hdr[kHeader] = {0x00, 0x01, 0x00, 0x00};
  d->size = head_len + obs_len + tail_len;

  uint8_t* obs = msg.observations._buffer;
  if (obs != nullptr && obs_len > 0 && room_before >= head_len && room_after >= size_t(tail_len) + kPad) {
    // One piece: head and tail written into the room around the caller's observations.
    uint8_t* start = obs - head_len;
    std::memcpy(start, hdr, kHeader);
    std::memcpy(start + kHeader, head.bytes().data(), head.bytes().size());
    std::memcpy(obs + obs_len, tail->bytes().data(), tail_len);
    std::memset(obs + obs_len + tail_len, 0, kPad);
    d->mid = start;
    d->mid_len = d->size;
    d->mid_padded = true;
    return d;
  }
  d->head_len = head_len;
  d->head = Owned(head_len);
  std::memcpy(d->head.get(), hdr, kHeader);
  std::memcpy(d->head.get() + kHeader, head.bytes().data(), head.bytes().size());
  d->mid = obs_len > 0 ? obs : nullptr;
  d->mid_len = obs_len;
  d->tail_len = tail_len;
  d->tail = Owned(tail_len);
  std::memcpy(d->tail.get(), tail->bytes().data(), tail_len);
  return d;
}

size_t TrajectoryTailroom(const TrajectoryShape& shape) {
  const TrajectoryShape& s = shape;
  // 8 sequences (length word + elements, each up to 7 bytes of alignment) and the schema word.
  const size_t elements = 4 * (3 * s.steps() + s.logits_size() + s.goals_size() + s.initial_state_size()) +
                          s.episode_start_size() + s.truncated_size();
  return elements + 8 * (4 + 7) + 4 + 7 + kPad;
}

bool IsGatheredTrajectory(const ddsi_serdata* d) {
  return d != nullptr && d->ops == &kSerdataOps && Cast(d)->gathered;
}

}  // namespace ssc::dds
