// Metrics of the setter side that do not need the models: the judge's ranking quality and the
// setter's feasibility calibration (paper appendix B.3, "Feasibility vs. score": mean solver
// success of setter goals per desired feasibility).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <span>

namespace ssc::setter {

// Area under the ROC curve of `scores` for binary `labels` (> 0.5 positive), ties counted
// half (Mann-Whitney). nullopt when the labels hold only one class.
std::optional<double> BinaryAuc(std::span<const float> scores, std::span<const float> labels);

// Mean solver success of setter-proposed goals in buckets of f of width 0.25:
// [0, 0.25), [0.25, 0.5), [0.5, 0.75), [0.75, 1]. A calibrated setter has rate(b) near the
// bucket's centre.
class FeasibilityCalibration {
 public:
  static constexpr int kBuckets = 4;
  static int BucketOf(float f);  // f outside [0, 1] is clamped into the end buckets
  void Add(float f, bool success);
  int64_t count(int bucket) const { return count_[static_cast<size_t>(bucket)]; }
  // Mean success in `bucket`; nullopt while it is empty.
  std::optional<double> success_rate(int bucket) const;
  void Reset();

 private:
  std::array<int64_t, kBuckets> count_{};
  std::array<int64_t, kBuckets> successes_{};
};

}  // namespace ssc::setter
