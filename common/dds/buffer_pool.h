// Byte buffers handed to TopicWriter::WriteShared: a buffer stays out of use while Cyclone
// still holds the sample that points at it (its shared_ptr use count is above 1), so a
// writer reuses only buffers nothing else references and never changes bytes in flight.
//
//   BufferPool pool(n);
//   std::shared_ptr<std::vector<uint8_t>> buf = pool.Acquire();  // free, size n
//   ... fill *buf, point msg.observations at it ...
//   writer.WriteShared(msg, buf);
//
// The pool grows to the number of samples in flight plus one (bounded by the writer's
// unacknowledged-data watermark); Acquire is for one thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace ssc::dds {

class BufferPool {
 public:
  explicit BufferPool(size_t bytes) : bytes_(bytes) {}

  // A buffer no sample references. `fresh` (optional) tells whether it was just allocated
  // (zero-filled) rather than reused (holding whatever it held last).
  std::shared_ptr<std::vector<uint8_t>> Acquire(bool* fresh = nullptr) {
    for (auto& b : buffers_) {
      if (b.use_count() == 1) {
        // The last other owner's release (an acq_rel decrement) is ordered before our reuse.
        std::atomic_thread_fence(std::memory_order_acquire);
        if (fresh) *fresh = false;
        return b;
      }
    }
    buffers_.push_back(std::make_shared<std::vector<uint8_t>>(bytes_));
    if (fresh) *fresh = true;
    return buffers_.back();
  }
  size_t size() const { return buffers_.size(); }
  size_t bytes() const { return bytes_; }

 private:
  size_t bytes_;
  std::vector<std::shared_ptr<std::vector<uint8_t>>> buffers_;
};

}  // namespace ssc::dds
