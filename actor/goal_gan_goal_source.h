// Goal source "goal_gan" (paper appendix D, the asynchronous Goal GAN of Florensa et al. 2017):
// goals from the newest generator published by setter_learner (setter.algorithm goal_gan) and
// from a goal memory of this actor's own. Its parts that need no DDS are here, for the tests.
//
//   - Each new goal is drawn from the memory with probability goal_gan.memory_fraction (1/3, as
//     Florensa et al.) when the memory holds any, else from the generator (noise of the goal's
//     dimension).
//   - Each goal is attempted goal_gan.attempts times in a row (the actor's next episodes, on
//     whichever of its environments starts one next), every attempt carrying the goal's id
//     (EpisodeResult.goal_id, from 1 per actor run), so the learner can label it from all of them.
//   - When the first attempt of a generated goal ends, the goal enters the memory with
//     probability goal_gan.memory_insert_probability (0.01): appendix D's cheap stand-in for
//     Florensa et al.'s distance test against every goal already kept. A full memory
//     (goal_gan.memory_size, 10,000) replaces a uniformly chosen goal.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/rng.h"
#include "common/base/status.h"

namespace ssc::actor {

// The goal_gan.* keys of the actor's side (goal_gan_keys.cc); the member initializers are the
// defaults (paper appendix D).
struct GoalGanSourceOptions {
  int memory_size = 10000;                 // goal_gan.memory_size
  double memory_insert_probability = 0.01;  // goal_gan.memory_insert_probability
  double memory_fraction = 1.0 / 3.0;      // goal_gan.memory_fraction
  static Result<GoalGanSourceOptions> FromConfig(const Config& config);
};
const ConfigTable<GoalGanSourceOptions>& GoalGanSourceKeys();

// Up to `capacity` goals of `goal_dim` floats; once full, an added goal replaces a uniformly
// chosen one.
class GoalMemory {
 public:
  GoalMemory(int capacity, int goal_dim);
  void Add(std::span<const float> goal, Rng& rng);
  // A uniformly chosen goal; requires size() > 0.
  void Sample(Rng& rng, std::span<float> out) const;
  int size() const { return size_; }
  int capacity() const { return capacity_; }
  int64_t added() const { return added_; }  // Add calls so far

 private:
  int capacity_, goal_dim_;
  int size_ = 0;
  int64_t added_ = 0;
  std::vector<float> goals_;  // capacity_ x goal_dim_
};

// Which goal each new episode gets, and the memory (see the top of this file).
class GoalGanSchedule {
 public:
  // Writes a new goal from the generator into its argument.
  using Generate = std::function<void(std::span<float>)>;
  GoalGanSchedule(const GoalGanSourceOptions& options, int attempts, int goal_dim, uint64_t seed);
  // Writes the next attempt's goal into `goal` and returns its id (>= 1).
  uint64_t Next(std::span<float> goal, const Generate& generate);
  // An attempt of goal `id` (whose values are `goal`) ended.
  void OnAttemptEnd(uint64_t id, std::span<const float> goal);

  const GoalMemory& memory() const { return memory_; }
  int64_t generated() const { return generated_; }      // goals drawn from the generator
  int64_t from_memory() const { return from_memory_; }  // goals drawn from the memory

 private:
  GoalGanSourceOptions options_;
  int attempts_;
  Rng rng_;
  GoalMemory memory_;
  std::vector<float> goal_;  // the goal being attempted
  uint64_t id_ = 0;          // its id (0: none yet)
  int left_ = 0;             // attempts of it still to start
  // Generated goals whose first attempt has not ended (the first end decides the memory).
  std::vector<uint64_t> undecided_;
  int64_t generated_ = 0, from_memory_ = 0;
};

}  // namespace ssc::actor
