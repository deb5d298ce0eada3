#include "common/dds/reader_set.h"

#include <algorithm>
#include <array>
#include <chrono>

namespace ssc::dds {

int DrainReader(dds_entity_t reader_or_condition) {
  constexpr size_t kChunk = 64;
  int total = 0;
  while (true) {
    std::array<void*, kChunk> ptrs{};
    std::array<dds_sample_info_t, kChunk> infos{};
    const dds_return_t n =
        dds_take(reader_or_condition, ptrs.data(), infos.data(), kChunk, static_cast<uint32_t>(kChunk));
    if (n <= 0) break;  // empty, or the handle is already gone
    (void)dds_return_loan(reader_or_condition, ptrs.data(), n);
    total += n;
    if (static_cast<size_t>(n) < kChunk) break;
  }
  return total;
}

void ReaderSet::Add(dds_entity_t reader, dds_entity_t drain_condition) {
  std::lock_guard<std::mutex> lock(mu_);
  readers_.push_back({reader, drain_condition});
}

void ReaderSet::Remove(dds_entity_t reader) {
  std::lock_guard<std::mutex> lock(mu_);
  readers_.erase(std::remove_if(readers_.begin(), readers_.end(), [&](const Entry& e) { return e.reader == reader; }),
                 readers_.end());
}

int ReaderSet::DrainAll() {
  std::lock_guard<std::mutex> lock(mu_);
  int total = 0;
  for (const Entry& e : readers_) total += DrainReader(e.condition);
  return total;
}

size_t ReaderSet::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return readers_.size();
}

ScopedDrainer::ScopedDrainer(std::shared_ptr<ReaderSet> set) : set_(std::move(set)) {
  if (!set_) return;
  thread_ = std::thread([this] {
    while (!stop_.load()) {
      set_->DrainAll();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
}

ScopedDrainer::~ScopedDrainer() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

}  // namespace ssc::dds
