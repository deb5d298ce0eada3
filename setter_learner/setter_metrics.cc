#include "setter_learner/setter_metrics.h"

#include <algorithm>
#include <numeric>
#include <vector>

#include "common/base/check.h"

namespace ssc::setter {

std::optional<double> BinaryAuc(std::span<const float> scores, std::span<const float> labels) {
  SSC_CHECK_EQ(scores.size(), labels.size());
  const size_t n = scores.size();
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t{0});
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  // Average ranks (1-based) over ties; the rank sum of the positives gives U.
  double positive_rank_sum = 0;
  int64_t positives = 0;
  for (size_t i = 0; i < n;) {
    size_t j = i;
    while (j < n && scores[order[j]] == scores[order[i]]) ++j;
    const double rank = 0.5 * static_cast<double>(i + 1 + j);  // mean of ranks i+1..j
    for (size_t k = i; k < j; ++k)
      if (labels[order[k]] > 0.5f) {
        positive_rank_sum += rank;
        ++positives;
      }
    i = j;
  }
  const int64_t negatives = static_cast<int64_t>(n) - positives;
  if (positives == 0 || negatives == 0) return std::nullopt;
  const double u = positive_rank_sum - 0.5 * static_cast<double>(positives) * static_cast<double>(positives + 1);
  return u / (static_cast<double>(positives) * static_cast<double>(negatives));
}

int FeasibilityCalibration::BucketOf(float f) {
  return std::clamp(static_cast<int>(f * static_cast<float>(kBuckets)), 0, kBuckets - 1);
}

void FeasibilityCalibration::Add(float f, bool success) {
  const size_t b = static_cast<size_t>(BucketOf(f));
  ++count_[b];
  if (success) ++successes_[b];
}

std::optional<double> FeasibilityCalibration::success_rate(int bucket) const {
  SSC_CHECK(bucket >= 0 && bucket < kBuckets);
  const size_t b = static_cast<size_t>(bucket);
  if (count_[b] == 0) return std::nullopt;
  return static_cast<double>(successes_[b]) / static_cast<double>(count_[b]);
}

void FeasibilityCalibration::Reset() {
  count_.fill(0);
  successes_.fill(0);
}

}  // namespace ssc::setter
