// A learner batch: B trajectories (common/trajectory/trajectory.h) stacked time-major. Every trajectory carries its own initial
// LSTM state, so trajectories from different actors and runs stack without splicing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/trajectory/trajectory.h"

namespace ssc::solver {

// B trajectories of one shape.
struct BatchShape : TrajectoryShape {
  int batch_size = 0;  // B
};

struct TrajectoryBatch {
  BatchShape shape;
  std::vector<uint8_t> observations;      // [T+1, B, H, W, C]
  std::vector<float> goals;               // [T+1, B, G]
  std::vector<uint8_t> episode_start;     // [T+1, B]
  std::vector<int32_t> actions;           // [T, B]
  std::vector<float> rewards;             // [T, B]
  std::vector<float> discounts;           // [T, B]
  std::vector<uint8_t> truncated;         // [T, B]: 1 where the step limit cut the episode
  std::vector<float> behaviour_logits;    // [T, B, A]
  std::vector<float> initial_state;       // [B, S]
  std::vector<int64_t> policy_versions;   // [B]

  explicit TrajectoryBatch(const BatchShape& s = {});
  // Copies `tv` into column b. Its shape must be the batch's and its lengths match it (checked:
  // a programmer error otherwise; received samples are validated upstream).
  void SetColumn(int b, const TrajectoryView& tv);
};

}  // namespace ssc::solver
