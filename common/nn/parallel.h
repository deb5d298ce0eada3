// Splits [0, n) over NumThreads() threads (the caller runs the first part). Internal to the
// conv kernels: only worth it for large work items, so callers pass whether to split.
#pragma once

#include <algorithm>
#include <cstdint>
#include <thread>
#include <vector>

#include "common/nn/graph.h"

namespace ssc::nn::internal {

// fn(part, begin, end) for parts 0..Parts(n)-1.
inline int Parts(int64_t n, bool split) {
  return split ? static_cast<int>(std::min<int64_t>(NumThreads(), n)) : 1;
}

template <typename F>
void ParallelFor(int64_t n, bool split, F&& fn) {
  const int parts = Parts(n, split);
  if (parts <= 1) {
    fn(0, int64_t{0}, n);
    return;
  }
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(parts - 1));
  auto range = [&](int p) { return std::make_pair(n * p / parts, n * (p + 1) / parts); };
  for (int p = 1; p < parts; ++p) {
    const auto [b, e] = range(p);
    threads.emplace_back([&fn, p, b = b, e = e] { fn(p, b, e); });
  }
  const auto [b0, e0] = range(0);
  fn(0, b0, e0);
  for (std::thread& t : threads) t.join();
}

}  // namespace ssc::nn::internal
