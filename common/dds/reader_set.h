// Why readers are drained before they are deleted (Cyclone DDS 0.10.2, reliable KEEP_ALL).
//
// A reliable KEEP_ALL reader whose history is full (max_samples_per_instance reached: the
// backpressure of qos_profiles.h) makes the receive thread that delivers a sample to it retry
// the store every 10 ms, inside one "awake" period, until there is room. dds_delete(reader)
// removes the reader from the entity index and then waits for the garbage collector, which
// waits for every thread that was awake when the delete started to move on. The receive
// thread never does (nobody takes from a reader that is being deleted, and the retry loop
// does not look at the entity index), so dds_delete blocks until the remote writer goes away.
// The receive threads are shared by all readers of the domain, so one full reader blocks the
// deletion of any other reader, too.
//
// The way out: immediately before a reader is deleted, take everything from every live
// reader of the participant. The blocked delivery then succeeds on its next retry, the
// receive thread leaves its awake period and the garbage collector can unmatch the reader;
// the writers need an acknowledgement round trip to refill the queues, which is far longer
// than the delete takes. tests/integration/dds (case delete_while_blocked) checks it.
#pragma once

#include <dds/dds.h>

#include <mutex>
#include <vector>

namespace ssc::dds {

// Takes and discards every sample a reader holds. Returns how many were discarded.
int DrainReader(dds_entity_t reader);

// The live readers of one Node (participant), for DrainAll before any reader is deleted.
class ReaderSet {
 public:
  void Add(dds_entity_t reader);
  void Remove(dds_entity_t reader);
  // Drains every registered reader (discarding what they hold). Returns the samples discarded.
  int DrainAll();
  size_t size() const;

 private:
  mutable std::mutex mu_;
  std::vector<dds_entity_t> readers_;
};

}  // namespace ssc::dds
