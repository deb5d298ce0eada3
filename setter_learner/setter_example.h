// One solver episode as the setter learner trains on it (the paper's "(first_observation,
// goal, reward)" tuple of appendix A.2, plus what the extra losses need), independent of DDS;
// a batch of them as columns, and the bounded replay the learner samples its batches from.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/base/rng.h"

namespace ssc::setter {

struct SetterExample {
  std::vector<float> goal;          // the goal the solver was given [goal_dim]
  float feasibility = 0.5f;         // the f the goal was set for (metrics only: the losses draw their own f)
  bool success = false;             // the solver achieved the goal (reward 1): the judge's label
  bool has_achieved_goal = false;   // the episode achieved some goal (validity sample)
  std::vector<float> achieved_goal;      // [goal_dim] when has_achieved_goal
  std::vector<float> conditioning;       // resize4: conditioning_size floats; else ignored
  std::vector<uint8_t> first_observation;  // resnet: H*W*C uint8 HWC; else ignored
  std::vector<float> desired_goal;       // desirability on: one sample of the desired distribution [goal_dim]
};

// Which columns a batch carries and their widths (0: the column is absent).
struct BatchShape {
  int goal_dim = 1;
  int conditioning_size = 0;     // resize4 floats per episode
  int64_t observation_size = 0;  // resnet: bytes of one first observation
  bool desired = false;          // desirability on: one desired goal per episode
};

// A batch of episodes as the columns judge, critic and setter read (row-major).
struct SetterBatch {
  int64_t n = 0;
  std::vector<float> goals;          // [n, goal_dim]
  std::vector<float> labels;         // [n]: 1 success, 0 failure
  std::vector<float> feasibility;    // [n]
  std::vector<int> achieved_rows;    // the rows with an achieved goal, ascending
  std::vector<float> achieved;       // [achieved_rows.size(), goal_dim]
  std::vector<float> conditioning;   // [n, conditioning_size]
  std::vector<uint8_t> observations;  // [n, observation_size]
  std::vector<float> desired;        // [n, goal_dim] when shape.desired

  void Clear();
};

// Packs `examples` into `out` (its buffers are reused). Sizes must fit `shape` (SSC_CHECK).
void PackBatch(std::span<const SetterExample> examples, const BatchShape& shape, SetterBatch& out);

// The most recent `capacity` examples as columnar rings; Sample draws uniformly (with
// replacement) among them, so the learner can keep training between arrivals
// (setter.replay_ratio steps per setter.batch_size new examples). Each example is stored once
// and a sample copies its rows straight into the batch's columns.
class SetterReplay {
 public:
  SetterReplay(int capacity, const BatchShape& shape);
  // Adds one example, overwriting the oldest when full. Sizes must fit the shape (SSC_CHECK;
  // the trainer's Validate checks them first).
  void Add(const SetterExample& example);
  // n rows drawn uniformly with replacement into a batch owned by the replay, valid until the
  // next Sample; requires size() > 0 and n > 0 (SSC_CHECK).
  const SetterBatch& Sample(int n, Rng& rng);
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int64_t total_added() const { return total_added_; }
  const BatchShape& shape() const { return shape_; }

 private:
  int capacity_;
  BatchShape shape_;
  int size_ = 0, next_ = 0;
  int64_t total_added_ = 0;
  // One slot per example: [capacity, width] each.
  std::vector<float> goals_, labels_, feasibility_, achieved_, conditioning_, desired_;
  std::vector<uint8_t> has_achieved_, observations_;
  SetterBatch batch_;
};

}  // namespace ssc::setter
