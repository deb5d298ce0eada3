// One solver episode as the setter learner trains on it (the paper's "(first_observation,
// goal, reward)" tuple of appendix A.2, plus what the extra losses need), independent of DDS,
// and the bounded replay the learner samples its batches from.
#pragma once

#include <cstdint>
#include <deque>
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

// The most recent `capacity` examples; Sample draws uniformly (with replacement) among them,
// so the learner can keep training between arrivals (setter.replay_ratio steps per
// setter.batch_size new examples).
class SetterReplay {
 public:
  explicit SetterReplay(int capacity);
  // Adds one example, evicting the oldest when full.
  void Add(SetterExample example);
  // n examples drawn uniformly with replacement; requires size() > 0 and n > 0 (SSC_CHECK).
  std::vector<SetterExample> Sample(int n, Rng& rng) const;
  int size() const { return static_cast<int>(items_.size()); }
  int capacity() const { return capacity_; }
  int64_t total_added() const { return total_added_; }

 private:
  int capacity_;
  std::deque<SetterExample> items_;
  int64_t total_added_ = 0;
};

}  // namespace ssc::setter
