#include "setter_learner/setter_example.h"

#include <algorithm>

#include "common/base/check.h"

namespace ssc::setter {

namespace {
size_t Size(int64_t v) { return static_cast<size_t>(v); }
}  // namespace

void SetterBatch::Clear() {
  n = 0;
  goals.clear();
  labels.clear();
  feasibility.clear();
  achieved_rows.clear();
  achieved.clear();
  conditioning.clear();
  observations.clear();
  desired.clear();
}

void PackBatch(std::span<const SetterExample> examples, const BatchShape& shape, SetterBatch& out) {
  SSC_CHECK_MSG(!examples.empty(), "setter step on an empty batch");
  const size_t d = Size(shape.goal_dim);
  out.Clear();
  out.n = static_cast<int64_t>(examples.size());
  for (size_t i = 0; i < examples.size(); ++i) {
    const SetterExample& e = examples[i];
    SSC_CHECK_EQ(e.goal.size(), d);
    out.goals.insert(out.goals.end(), e.goal.begin(), e.goal.end());
    out.labels.push_back(e.success ? 1.f : 0.f);
    out.feasibility.push_back(e.feasibility);
    if (e.has_achieved_goal) {
      SSC_CHECK_EQ(e.achieved_goal.size(), d);
      out.achieved.insert(out.achieved.end(), e.achieved_goal.begin(), e.achieved_goal.end());
      out.achieved_rows.push_back(static_cast<int>(i));
    }
    if (shape.conditioning_size > 0) {
      SSC_CHECK_EQ(e.conditioning.size(), Size(shape.conditioning_size));
      out.conditioning.insert(out.conditioning.end(), e.conditioning.begin(), e.conditioning.end());
    }
    if (shape.observation_size > 0) {
      SSC_CHECK_EQ(e.first_observation.size(), Size(shape.observation_size));
      out.observations.insert(out.observations.end(), e.first_observation.begin(), e.first_observation.end());
    }
    if (shape.desired) {
      SSC_CHECK_EQ(e.desired_goal.size(), d);
      out.desired.insert(out.desired.end(), e.desired_goal.begin(), e.desired_goal.end());
    }
  }
}

SetterReplay::SetterReplay(int capacity, const BatchShape& shape) : capacity_(capacity), shape_(shape) {
  SSC_CHECK_GT(capacity, 0);
  SSC_CHECK_GT(shape.goal_dim, 0);
  const size_t c = Size(capacity), d = Size(shape.goal_dim);
  goals_.resize(c * d);
  labels_.resize(c);
  feasibility_.resize(c);
  has_achieved_.resize(c);
  achieved_.resize(c * d);
  conditioning_.resize(c * Size(shape.conditioning_size));
  observations_.resize(c * Size(shape.observation_size));
  if (shape.desired) desired_.resize(c * d);
}

void SetterReplay::Add(const SetterExample& e) {
  const size_t d = Size(shape_.goal_dim), slot = Size(next_);
  SSC_CHECK_EQ(e.goal.size(), d);
  std::copy(e.goal.begin(), e.goal.end(), goals_.begin() + static_cast<std::ptrdiff_t>(slot * d));
  labels_[slot] = e.success ? 1.f : 0.f;
  feasibility_[slot] = e.feasibility;
  has_achieved_[slot] = e.has_achieved_goal ? 1 : 0;
  if (e.has_achieved_goal) {
    SSC_CHECK_EQ(e.achieved_goal.size(), d);
    std::copy(e.achieved_goal.begin(), e.achieved_goal.end(), achieved_.begin() + static_cast<std::ptrdiff_t>(slot * d));
  }
  if (const size_t k = Size(shape_.conditioning_size); k > 0) {
    SSC_CHECK_EQ(e.conditioning.size(), k);
    std::copy(e.conditioning.begin(), e.conditioning.end(), conditioning_.begin() + static_cast<std::ptrdiff_t>(slot * k));
  }
  if (const size_t k = Size(shape_.observation_size); k > 0) {
    SSC_CHECK_EQ(e.first_observation.size(), k);
    std::copy(e.first_observation.begin(), e.first_observation.end(),
              observations_.begin() + static_cast<std::ptrdiff_t>(slot * k));
  }
  if (shape_.desired) {
    SSC_CHECK_EQ(e.desired_goal.size(), d);
    std::copy(e.desired_goal.begin(), e.desired_goal.end(), desired_.begin() + static_cast<std::ptrdiff_t>(slot * d));
  }
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++total_added_;
}

const SetterBatch& SetterReplay::Sample(int n, Rng& rng) {
  SSC_CHECK_GT(n, 0);
  SSC_CHECK_MSG(size_ > 0, "sampling an empty setter replay");
  const size_t d = Size(shape_.goal_dim), kc = Size(shape_.conditioning_size), ko = Size(shape_.observation_size);
  SetterBatch& b = batch_;
  b.Clear();
  b.n = n;
  // The ring's slots [0, size_) hold the newest size_ examples in some order; the order does
  // not matter to a uniform draw.
  const auto append = [](auto& to, const auto& from, size_t slot, size_t width) {
    const auto begin = from.begin() + static_cast<std::ptrdiff_t>(slot * width);
    to.insert(to.end(), begin, begin + static_cast<std::ptrdiff_t>(width));
  };
  for (int i = 0; i < n; ++i) {
    const size_t s = static_cast<size_t>(rng.UniformInt(static_cast<uint64_t>(size_)));
    append(b.goals, goals_, s, d);
    b.labels.push_back(labels_[s]);
    b.feasibility.push_back(feasibility_[s]);
    if (has_achieved_[s]) {
      b.achieved_rows.push_back(i);
      append(b.achieved, achieved_, s, d);
    }
    if (kc > 0) append(b.conditioning, conditioning_, s, kc);
    if (ko > 0) append(b.observations, observations_, s, ko);
    if (shape_.desired) append(b.desired, desired_, s, d);
  }
  return b;
}

}  // namespace ssc::setter
