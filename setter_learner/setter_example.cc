#include "setter_learner/setter_example.h"

#include "common/base/check.h"

namespace ssc::setter {

SetterReplay::SetterReplay(int capacity) : capacity_(capacity) { SSC_CHECK_GT(capacity, 0); }

void SetterReplay::Add(SetterExample example) {
  if (size() == capacity_) items_.pop_front();
  items_.push_back(std::move(example));
  ++total_added_;
}

std::vector<SetterExample> SetterReplay::Sample(int n, Rng& rng) const {
  SSC_CHECK_GT(n, 0);
  SSC_CHECK_MSG(!items_.empty(), "sampling an empty setter replay");
  std::vector<SetterExample> out;
  out.reserve(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) out.push_back(items_[static_cast<size_t>(rng.UniformInt(items_.size()))]);
  return out;
}

}  // namespace ssc::setter
