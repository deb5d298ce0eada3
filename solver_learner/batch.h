// A learner batch: B trajectories stacked time-major. Every trajectory carries its own initial
// LSTM state, so trajectories from different actors and runs stack without splicing.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace ssc::solver {

struct BatchShape {
  int unroll_length = 0;  // T
  int batch_size = 0;     // B
  int height = 0, width = 0, channels = 0;
  int num_actions = 0;    // A
  int goal_dim = 0;       // G
  int state_size = 0;     // S
  int obs_size() const { return height * width * channels; }
};

// One trajectory in topic layout (lengths as in the Trajectory topic; validated upstream).
struct TrajectoryView {
  std::span<const uint8_t> observations;    // (T+1)*H*W*C
  std::span<const int32_t> actions;         // T
  std::span<const float> rewards;           // T
  std::span<const float> discounts;         // T: 0 at an episode end, else 1
  std::span<const float> behaviour_logits;  // T*A
  std::span<const float> goals;             // (T+1)*G
  std::span<const uint8_t> episode_start;   // T+1 (bool bytes)
  std::span<const float> initial_state;     // S
  int64_t policy_version = -1;
};

struct TrajectoryBatch {
  BatchShape shape;
  std::vector<uint8_t> observations;      // [T+1, B, H, W, C]
  std::vector<float> goals;               // [T+1, B, G]
  std::vector<uint8_t> episode_start;     // [T+1, B]
  std::vector<int32_t> actions;           // [T, B]
  std::vector<float> rewards;             // [T, B]
  std::vector<float> discounts;           // [T, B]
  std::vector<float> behaviour_logits;    // [T, B, A]
  std::vector<float> initial_state;       // [B, S]
  std::vector<int64_t> policy_versions;   // [B]

  explicit TrajectoryBatch(const BatchShape& s = {});
  // Copies `tv` into column b (lengths are checked: a programmer error if they differ).
  void SetColumn(int b, const TrajectoryView& tv);
};

}  // namespace ssc::solver
