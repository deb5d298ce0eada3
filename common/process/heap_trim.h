// Giving the heap's free pages back to the system, every process.heap_trim_s.
//
// The DDS node serves multi-megabyte samples from the heap instead of fresh mmaps (mallopt in
// common/dds/node.cc: M_MMAP_THRESHOLD 32 MB, M_TRIM_THRESHOLD 256 MB), so glibc keeps every
// page it ever used: Cyclone's 1 MB receive buffers and the parameter samples land at shifting
// places in the arenas, and the process's resident memory creeps up with its live heap flat.
// Measured on the 30-minute soak (location/remedy.yaml, 4 actors): actors +4-9% after the
// 5-minute warm-up, 60-100 kB a minute, while heaptrack showed the actor's live heap flat
// (7.66-7.70 MB over 15 minutes); one malloc_trim(0) took an actor from 31.2 MB to 28.0 MB,
// below its size after the warm-up. malloc_trim returns the whole free pages of every arena
// (madvise) and the main heap's top; the buffers in use stay mapped, so a sample buffer
// page-faults again at most once per trim, not once per sample as with fresh mmaps.
#pragma once

#include <cstdint>

namespace ssc::process {

// This process's resident set (VmRSS) in bytes, from /proc/self/statm; 0 if unreadable.
int64_t ResidentBytes();

// malloc_trim(0) now; returns the seconds it took.
double TrimHeap();

// TrimHeap at most every interval_s (0: never), driven by a caller's periodic loop (the status
// heartbeat thread).
class HeapTrimmer {
 public:
  HeapTrimmer(double interval_s, double now_s) : interval_s_(interval_s), last_s_(now_s) {}
  // Trims if interval_s has passed since the last trim (or construction); true if it did.
  bool MaybeTrim(double now_s);
  int64_t trims() const { return trims_; }
  double seconds() const { return seconds_; }  // spent trimming, in total

 private:
  double interval_s_;
  double last_s_;
  int64_t trims_ = 0;
  double seconds_ = 0.0;
};

}  // namespace ssc::process
