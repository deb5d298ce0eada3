#include "common/dds/reader_set.h"

#include <algorithm>
#include <array>

namespace ssc::dds {

int DrainReader(dds_entity_t reader) {
  constexpr size_t kChunk = 64;
  int total = 0;
  while (true) {
    std::array<void*, kChunk> ptrs{};
    std::array<dds_sample_info_t, kChunk> infos{};
    const dds_return_t n = dds_take(reader, ptrs.data(), infos.data(), kChunk, static_cast<uint32_t>(kChunk));
    if (n <= 0) break;  // empty, or the reader is already gone
    (void)dds_return_loan(reader, ptrs.data(), n);
    total += n;
    if (static_cast<size_t>(n) < kChunk) break;
  }
  return total;
}

void ReaderSet::Add(dds_entity_t reader) {
  std::lock_guard<std::mutex> lock(mu_);
  readers_.push_back(reader);
}

void ReaderSet::Remove(dds_entity_t reader) {
  std::lock_guard<std::mutex> lock(mu_);
  readers_.erase(std::remove(readers_.begin(), readers_.end(), reader), readers_.end());
}

int ReaderSet::DrainAll() {
  std::lock_guard<std::mutex> lock(mu_);
  int total = 0;
  for (dds_entity_t r : readers_) total += DrainReader(r);
  return total;
}

size_t ReaderSet::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return readers_.size();
}

}  // namespace ssc::dds
