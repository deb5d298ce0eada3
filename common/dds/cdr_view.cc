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
    static_assert(std::is_arithmetic_v<T>);
    SSC_RETURN_IF_ERROR(Align(sizeof(T), field));
    if (size_ - pos_ < sizeof(T)) return Truncated(field);
    std::memcpy(v, base_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    if constexpr (std::is_same_v<T, bool>) {
      if (base_[pos_ - 1] > 1) return InvalidArgument(std::string("CDR boolean '") + field + "' is not 0 or 1");
    }
    return Status::Ok();
  }

  // An enum (4 bytes in CDR and CDR2): values outside [0, max] are an error, as in Cyclone's
  // own deserializer, so the C enum never holds a value it has no enumerator for.
  template <class E>
  Status ReadEnum(E* v, uint32_t max, const char* field) {
    uint32_t raw = 0;
    SSC_RETURN_IF_ERROR(Read(&raw, field));
    if (raw > max) {
      return InvalidArgument(std::string("CDR enum '") + field + "' value " + std::to_string(raw) + " out of range");
    }
    *v = static_cast<E>(raw);
    return Status::Ok();
  }

  // A string: its length (with the terminating NUL), the characters and the NUL; the field
  // points at the characters in place. A missing or early NUL is an error.
  Status ViewString(char** s, const char* field) {
    uint32_t n = 0;
    SSC_RETURN_IF_ERROR(Read(&n, field));
    if (n == 0 || n > size_ - pos_) {
      return InvalidArgument(std::string("CDR string '") + field + "' of " + std::to_string(n) +
                             " bytes overruns the sample or has no terminator");
    }
    const char* p = reinterpret_cast<const char*>(base_ + pos_);
    if (p[n - 1] != '\0' || std::memchr(p, '\0', n - 1) != nullptr) {
      return InvalidArgument(std::string("CDR string '") + field + "' is not terminated where its length says");
    }
    *s = const_cast<char*>(p);
    pos_ += n;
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

// The cursor over the bytes after the 4-byte encapsulation header.
Result<CdrCursor> Open(const uint8_t* data, size_t size) {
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
  return CdrCursor(data + 4, size - 4, max_align);
}

}  // namespace

Status ParseTrajectoryCdr(const uint8_t* data, size_t size, Trajectory* out) {
  SSC_ASSIGN_OR_RETURN(CdrCursor c, Open(data, size));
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

// Field order of idl/ssc_topics.idl.
Status ParseEpisodeResultCdr(const uint8_t* data, size_t size, EpisodeResult* out) {
  SSC_ASSIGN_OR_RETURN(CdrCursor c, Open(data, size));
  EpisodeResult& e = *out;
  e = EpisodeResult{};
  SSC_RETURN_IF_ERROR(c.Read(&e.actor_id, "actor_id"));
  SSC_RETURN_IF_ERROR(c.Read(&e.run_id, "run_id"));
  SSC_RETURN_IF_ERROR(c.Read(&e.sequence, "sequence"));
  SSC_RETURN_IF_ERROR(c.Read(&e.schema, "schema"));
  SSC_RETURN_IF_ERROR(c.Read(&e.obs_height, "obs_height"));
  SSC_RETURN_IF_ERROR(c.Read(&e.obs_width, "obs_width"));
  SSC_RETURN_IF_ERROR(c.Read(&e.obs_channels, "obs_channels"));
  SSC_RETURN_IF_ERROR(c.View(&e.first_observation, "first_observation"));
  SSC_RETURN_IF_ERROR(c.View(&e.conditioning, "conditioning"));
  SSC_RETURN_IF_ERROR(c.View(&e.goal, "goal"));
  SSC_RETURN_IF_ERROR(c.Read(&e.feasibility, "feasibility"));
  SSC_RETURN_IF_ERROR(c.Read(&e.reward, "reward"));
  SSC_RETURN_IF_ERROR(c.Read(&e.has_achieved_goal, "has_achieved_goal"));
  SSC_RETURN_IF_ERROR(c.View(&e.achieved_goal, "achieved_goal"));
  SSC_RETURN_IF_ERROR(c.Read(&e.setter_version, "setter_version"));
  SSC_RETURN_IF_ERROR(c.Read(&e.solver_version, "solver_version"));
  SSC_RETURN_IF_ERROR(c.Read(&e.episode_length, "episode_length"));
  SSC_RETURN_IF_ERROR(c.ReadEnum(&e.goal_source, uint32_t(kGoalEval), "goal_source"));
  SSC_RETURN_IF_ERROR(c.View(&e.desired_goal, "desired_goal"));
  return c.Read(&e.goal_id, "goal_id");
}

Status ParseParametersCdr(const uint8_t* data, size_t size, Parameters* out) {
  SSC_ASSIGN_OR_RETURN(CdrCursor c, Open(data, size));
  Parameters& p = *out;
  p = Parameters{};
  SSC_RETURN_IF_ERROR(c.Read(&p.learner_run_id, "learner_run_id"));
  SSC_RETURN_IF_ERROR(c.Read(&p.version, "version"));
  SSC_RETURN_IF_ERROR(c.Read(&p.schema, "schema"));
  SSC_RETURN_IF_ERROR(c.Read(&p.layout_hash, "layout_hash"));
  SSC_RETURN_IF_ERROR(c.ViewString(&p.model, "model"));
  return c.View(&p.blob, "blob");
}

}  // namespace ssc::dds
