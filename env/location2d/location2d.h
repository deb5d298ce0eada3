// "location2d": 2D location finding in an L-shaped room (paper supplementary figure on the
// location-finding curriculum). See env/README.md for the full rules.
//
// A bounding box of size x size cells (default 16) in coordinates x right, y up, origin at the
// bottom-left corner. The room fills the bottom-left room x room cells (default 10) minus
// their upper-right quadrant (x >= room/2 and y >= room/2): an L. The agent moves with 4
// actions between room cells; leaving the room is a no-op. Goal: (x, y) in [0, size]^2;
// success when the agent's cell contains the goal point (floor(x), floor(y)). The achieved
// goal is always the agent's cell centre. Observation: the box, `cell_px` pixels per cell
// (default 2 => 32x32x3), outside dark, floor grey, agent white; the goal is not drawn.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "env/env.h"
#include "env/location2d/location2d_spec.h"

namespace ssc::env {

class Location2dEnv : public Env {
 public:
  enum Action { kUp = 0, kDown = 1, kLeft = 2, kRight = 3 };

  explicit Location2dEnv(const Location2dConfig& config);

  int box_size() const { return size_; }
  int agent_x() const { return x_; }
  int agent_y() const { return y_; }
  bool InRoom(int x, int y) const;
  // Every room cell (x, y), in a fixed order.
  const std::vector<std::pair<int, int>>& room_cells() const { return room_cells_; }
  // Shortest-path first action from the agent to cell (x, y); -1 if unreachable or already there.
  int FirstActionTo(int x, int y) const;
  int DistanceTo(int x, int y) const;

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
  void Distances(int tx, int ty, std::vector<int>& dist) const;
  void DrawCell(int x, int y, const uint8_t* rgb);
  void UniformInCell(Rng& rng, const std::pair<int, int>& cell, std::span<float> out) const;

  int size_, room_, cell_px_;
  int x_ = 0, y_ = 0;
  std::vector<std::pair<int, int>> room_cells_;
  std::vector<std::pair<int, int>> desired_cells_;  // the upper arm of the L
  std::vector<uint8_t> background_;  // the room without the agent
  std::vector<uint8_t> image_;       // the current observation, updated incrementally
};

}  // namespace ssc::env
