#include "common/dds/cdr_view.h"

#include <cstring>
#include <string>
#include <type_traits>

namespace ssc::dds {
namespace {

// Reads primitives and sequences of primitives in place; positions are relative to the byte
// after the encapsulation header, where CDR alignment starts.
class CdrCursor {
 public:
  CdrCursor(const uint8_t* base, size_t size, size_t max_align) : base_(base), size_(size), max_align_(max_align) {}

  template <class T>
  Status Read(T* v, const char* field) {
    SSC_RETURN_IF_ERROR(Align(sizeof(T), field));
    if (size_ - pos_ < sizeof(T)) return Truncated(field);
    std::memcpy(v, base_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }

  // A sequence<T> of a generated struct: points its _buffer into the CDR bytes.
  template <class Seq>
  Status View(Seq* seq, const char* field) {
    using T = std::remove_pointer_t<decltype(seq->_buffer)>;
    uint32_t n = 0;
    SSC_RETURN_IF_ERROR(Read(&n, field));
    if (n > 0) SSC_RETURN_IF_ERROR(Align(sizeof(T), field));
    if (n > (size_ - pos_) / sizeof(T)) {
      return InvalidArgument(std::string("CDR sequence '") + field + "' of " + std::to_string(n) +
                             " elements overruns the sample");
    }
    const uint8_t* p = base_ + pos_;
    if (reinterpret_cast<uintptr_t>(p) % alignof(T) != 0) {
      return InvalidArgument(std::string("CDR sequence '") + field + "' is misaligned in memory");
    }
    if constexpr (std::is_same_v<T, bool>) {
      for (uint32_t i = 0; i < n; ++i) {
        if (p[i] > 1) return InvalidArgument(std::string("CDR boolean in '") + field + "' is not 0 or 1");
      }
    }
    seq->_buffer = n > 0 ? const_cast<T*>(reinterpret_cast<const T*>(p)) : nullptr;
    seq->_length = n;
    seq->_maximum = n;
    seq->_release = false;
    pos_ += size_t(n) * sizeof(T);
    return Status::Ok();
  }

 private:
  Status Align(size_t n, const char* field) {
    const size_t a = n < max_align_ ? n : max_align_;
    const size_t p = (pos_ + a - 1) / a * a;
    if (p > size_) return Truncated(field);
    pos_ = p;
    return Status::Ok();
  }
  static Status Truncated(const char* field) {
    return InvalidArgument(std::string("CDR sample truncated at '") + field + "'");
  }

  const uint8_t* base_;
  size_t size_;
  size_t max_align_;
  size_t pos_ = 0;
};

}  // namespace

Status ParseTrajectoryCdr(const uint8_t* data, size_t size, Trajectory* out) {
  if (size < 4) return InvalidArgument("CDR sample shorter than its 4-byte header");
  // Encapsulation identifier, big-endian on the wire: 0x0001 CDR_LE, 0x0007 CDR2_LE.
  const unsigned kind = (unsigned(data[0]) << 8) | data[1];
  size_t max_align = 0;
  if (kind == 0x0001) {
    max_align = 8;
  } else if (kind == 0x0007) {
    max_align = 4;
  } else {
    return InvalidArgument("unsupported CDR encapsulation 0x" + std::to_string(kind) +
                           " (only little-endian plain CDR and CDR2)");
  }
  CdrCursor c(data + 4, size - 4, max_align);
  Trajectory& t = *out;
  t = Trajectory{};
  return VisitTrajectoryFields(t, [&c](auto& field, const char* name) {
    if constexpr (kIsSequence<std::remove_reference_t<decltype(field)>>) {
      return c.View(&field, name);
    } else {
      return c.Read(&field, name);
    }
  });
}

}  // namespace ssc::dds
