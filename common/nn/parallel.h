// Splits [0, n) over NumThreads() threads (the caller runs the first part). Internal to the
// conv kernels: only worth it for large work items, so callers pass whether to split.
//
// The other parts run on a persistent pool (parallel.cc): starting a std::thread per part on
// every conv call cost ~0.1 ms per call and made 2-thread inference at 72x96 scale 1.14x
// instead of ~1.8x (tests/bench/nn).
#pragma once

#include <algorithm>
#include <cstdint>
#include <functional>

#include "common/nn/graph.h"

namespace ssc::nn::internal {

// fn(part, begin, end) for parts 0..Parts(n)-1.
inline int Parts(int64_t n, bool split) {
  return split ? static_cast<int>(std::min<int64_t>(NumThreads(), n)) : 1;
}

// Runs task(p) for every p in [0, parts): p = 0 on the calling thread, the rest on the pool.
// Returns when all are done. Calls from several threads are serialized.
void RunParts(int parts, const std::function<void(int)>& task);

template <typename F>
void ParallelFor(int64_t n, bool split, F&& fn) {
  const int parts = Parts(n, split);
  if (parts <= 1) {
    fn(0, int64_t{0}, n);
    return;
  }
  RunParts(parts, [&](int p) { fn(p, n * p / parts, n * (p + 1) / parts); });
}

}  // namespace ssc::nn::internal
