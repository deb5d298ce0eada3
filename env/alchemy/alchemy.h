// "alchemy": grid-world alchemy (paper appendix B.2). See env/README.md for the full rules.
//
// Grid 11x11 (a 9x9 room inside a wall of width 1), `objects` two-coloured objects on distinct
// room cells other than the agent's start. Each colour has red and blue uniform in [0,1] and
// green 0. Walking onto an object picks it up; it cannot be put down; picking up another
// combines them by component-wise max. Goal = an object: (colour1 red, colour1 blue,
// colour2 red, colour2 blue) in [0,1]^4; success when the carried object is within
// `epsilon` of it in max-abs (L-infinity) distance. Nothing carried => no achieved goal.
//
// Render: every cell is 2x2 pixels (22x22x3). An object shows colour 1 in its left pixel
// column and colour 2 in its right one; the agent is white; floor (40,40,40), wall
// (120,120,120) - both have green > 0, so a pixel with green 0 is always an object. The
// carried object is drawn over the upper-left wall cell (0,0).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "env/alchemy/alchemy_spec.h"
#include "env/env.h"

namespace ssc::env {

class AlchemyEnv : public Env {
 public:
  static constexpr int kGrid = AlchemyConfig::kGrid;
  static constexpr int kCellPx = AlchemyConfig::kCellPx;
  static constexpr int kMaxObjects = AlchemyConfig::kMaxObjects;
  enum Action { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };
  using Object = std::array<float, 4>;  // c1 red, c1 blue, c2 red, c2 blue

  explicit AlchemyEnv(const AlchemyConfig& config);

  int num_objects() const { return num_objects_; }
  float epsilon() const { return epsilon_; }
  int agent_row() const { return agent_r_; }
  int agent_col() const { return agent_c_; }
  int object_row(int i) const { return obj_r_[i]; }
  int object_col(int i) const { return obj_c_[i]; }
  const Object& object(int i) const { return objects_[i]; }
  bool object_on_floor(int i) const { return (picked_mask_ >> i & 1u) == 0; }
  uint32_t picked_mask() const { return picked_mask_; }
  bool carrying() const { return picked_mask_ != 0; }
  const Object& carried() const { return carried_; }
  // Component-wise max of the objects in `mask` (non-empty).
  Object Combine(uint32_t mask) const;
  // Shortest number of steps to pick up exactly the floor objects in `mask` from the current
  // state, stepping on no other floor object; -1 if impossible.
  int CollectSteps(uint32_t mask) const;
  // The first action of such a shortest plan; -1 if impossible or mask is empty.
  int CollectFirstAction(uint32_t mask) const;
  static bool IsWall(int r, int c) { return r == 0 || c == 0 || r == kGrid - 1 || c == kGrid - 1; }

 protected:
  void DoReset(Rng& rng) override;
  void DoStep(int action) override;
  void DoObserve(std::span<uint8_t> out) const override;
  bool DoAchievedGoal(std::span<float> out) const override;
  bool DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const override;
  bool DoSampleValidGoal(Rng& rng, std::span<float> out) const override;
  std::optional<bool> DoIsValidGoal(std::span<const float> goal) const override;
  void DoSampleDesiredGoal(Rng& rng, std::span<float> out) const override;
  void DoSampleEvalGoal(Rng& rng, std::span<float> out) const override;

 private:
  static constexpr int kCells = kGrid * kGrid;
  // BFS distances from cell `from` over room cells, with cells in `blocked` impassable.
  void Distances(int from, const std::array<bool, kCells>& blocked, std::array<int16_t, kCells>& dist) const;
  // Shortest tour from `start` over the floor objects of `mask`, others blocked: total steps
  // and the first target of an optimal order (Held-Karp over BFS distances).
  int Plan(uint32_t mask, int* first_target) const;
  void DrawCell(int r, int c);
  void DrawCarried();
  void WriteGoal(uint32_t mask, std::span<float> out) const;
  uint32_t UniformMaskOfSize(Rng& rng, int size) const;

  int num_objects_;
  float epsilon_;
  int agent_r_ = 1, agent_c_ = 1;
  std::array<Object, kMaxObjects> objects_{};
  std::array<int, kMaxObjects> obj_r_{}, obj_c_{};
  std::array<int8_t, kCells> object_at_{};  // object index on the floor at a cell, or -1
  uint32_t picked_mask_ = 0;
  Object carried_{};
  std::vector<uint8_t> image_;  // the current observation, updated incrementally
};

}  // namespace ssc::env
