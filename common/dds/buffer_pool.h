// Byte buffers for TopicWriter::WriteShared. A sample written that way points at the buffer
// until every reader has acknowledged it, so the writer must not change the bytes while the
// buffer is shared (use_count() > 1). Unshare swaps such a buffer for one nothing references:
//
//   BufferPool pool(n);
//   std::shared_ptr<std::vector<uint8_t>> buf;
//   pool.Unshare(buf);                 // a buffer only we hold, n bytes at pool.Payload(buf)
//   ... fill them, point msg.observations at them ...
//   writer.WriteShared(msg, buf);      // Cyclone holds buf while the sample is in flight
//   pool.Unshare(buf);                 // buf again, or a free one if it is still in flight
//
// The pool keeps the buffers it took back and grows to the number of samples in flight plus
// one (bounded by the writer's unacknowledged-data watermark). One thread uses a pool.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

namespace ssc::dds {

class BufferPool {
 public:
  using Buffer = std::shared_ptr<std::vector<uint8_t>>;
  // Each buffer holds `headroom` + `bytes` + `tailroom` bytes; the payload starts at
  // Payload(b). WriteShared can serialize a sample's other fields into the room around it.
  explicit BufferPool(size_t bytes, size_t headroom = 0, size_t tailroom = 0)
      : bytes_(bytes), headroom_(headroom), tailroom_(tailroom) {}
  uint8_t* Payload(const Buffer& b) const { return b->data() + headroom_; }

  // Leaves `b` as a buffer only the caller holds: `b` itself if it is not shared, else one the
  // pool has back from an acknowledged sample, else a new one. Returns true if `b` changed (its
  // contents are then those of an earlier use, or zeros for a new buffer).
  bool Unshare(Buffer& b) {
    if (b && b.use_count() == 1) {
      std::atomic_thread_fence(std::memory_order_acquire);  // see Take
      return false;
    }
    Return(std::move(b));
    b = Take();
    return true;
  }
  // Gives a buffer back; Unshare hands it out again once nothing else references it.
  void Return(Buffer b) {
    if (b) held_.push_back(std::move(b));
  }
  // Buffers allocated so far (in use, in flight or back in the pool).
  size_t allocated() const { return allocated_; }
  size_t bytes() const { return bytes_; }
  size_t headroom() const { return headroom_; }
  size_t tailroom() const { return tailroom_; }

 private:
  Buffer Take() {
    for (size_t i = 0; i < held_.size(); ++i) {
      if (held_[i].use_count() == 1) {
        // The last sample's release (an acq_rel decrement on Cyclone's thread) happens before
        // our writes into the buffer.
        std::atomic_thread_fence(std::memory_order_acquire);
        Buffer b = std::move(held_[i]);
        held_[i] = std::move(held_.back());
        held_.pop_back();
        return b;
      }
    }
    ++allocated_;
    return std::make_shared<std::vector<uint8_t>>(headroom_ + bytes_ + tailroom_);
  }

  size_t bytes_, headroom_, tailroom_;
  size_t allocated_ = 0;
  std::vector<Buffer> held_;  // taken back; in flight until their use count drops to 1
};

}  // namespace ssc::dds
