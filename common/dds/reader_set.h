// Why readers are drained while they are deleted (Cyclone DDS 0.10.2, reliable KEEP_ALL).
//
// A reliable KEEP_ALL reader whose history is full (max_samples_per_instance reached: the
// backpressure of qos_profiles.h) makes the delivery thread that stores a sample in it retry
// the store every 10 ms, inside one "awake" period, until there is room. dds_delete(reader)
// closes the reader's handle (nothing can take from the reader itself any more) and then
// waits for the garbage collector, which waits for every thread that was awake when the
// delete started to move on. The delivery thread never does: nobody takes from a reader being
// deleted, and the retry loop does not look at whether its reader is going away. So
// dds_delete blocks until the remote writer goes away. The delivery threads are shared by all
// readers of the domain, so one full reader blocks the deletion of any other reader, too.
//
// A single drain just before the delete is not enough: the writers' unacknowledged samples
// already in the socket buffers refill the history before the collector runs (tests showed
// about 1 hang in 6 on a loaded 2-core machine). The way out that holds: every reader gets a
// read condition (DDS_ANY_STATE) that is registered here. The condition is a child of the
// reader and Cyclone deletes children only after the reader's close has finished waiting for
// the collector, so taking through the condition still works while the reader's own handle is
// closed. A ScopedDrainer keeps taking from every registered condition, every millisecond,
// for as long as a reader (or the participant) is being deleted; the blocked store succeeds on
// its next retry, the delivery thread moves on and the delete completes.
// tests/integration/dds (case delete_while_blocked) checks it.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace ssc::dds {

// Takes and discards every sample `reader_or_condition` holds. Returns how many were discarded
// (0 when empty or when the handle is already gone).
int DrainReader(dds_entity_t reader_or_condition);

// The live readers of one Node (participant), each with the read condition to drain it by.
class ReaderSet {
 public:
  void Add(dds_entity_t reader, dds_entity_t drain_condition);
  void Remove(dds_entity_t reader);
  // Drains every registered reader through its condition (discarding what they hold).
  // Returns the samples discarded.
  int DrainAll();
  size_t size() const;

 private:
  struct Entry {
    dds_entity_t reader;
    dds_entity_t condition;
  };
  mutable std::mutex mu_;
  std::vector<Entry> readers_;
};

// While alive, a thread drains every reader of `set` once per millisecond. Wrap every
// dds_delete that deletes a reader (directly, or through its participant) in one.
class ScopedDrainer {
 public:
  explicit ScopedDrainer(std::shared_ptr<ReaderSet> set);
  ~ScopedDrainer();
  ScopedDrainer(const ScopedDrainer&) = delete;
  ScopedDrainer& operator=(const ScopedDrainer&) = delete;

 private:
  std::shared_ptr<ReaderSet> set_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace ssc::dds
