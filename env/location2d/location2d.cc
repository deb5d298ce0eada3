#include "env/location2d/location2d.h"

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace ssc::env {
namespace {
constexpr uint8_t kOutside[3] = {16, 16, 16};
constexpr uint8_t kFloor[3] = {128, 128, 128};
constexpr uint8_t kAgent[3] = {255, 255, 255};
constexpr int kDx[4] = {0, 0, -1, 1};  // up, down, left, right
constexpr int kDy[4] = {1, -1, 0, 0};
}  // namespace

Location2dEnv::Location2dEnv(const Location2dConfig& config)
    : Env(config.Spec()), size_(config.size), room_(config.room), cell_px_(config.cell_px) {
  SSC_CHECK_GE(room_, 2);
  SSC_CHECK_LE(room_, size_);
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x)
      if (InRoom(x, y)) {
        room_cells_.emplace_back(x, y);
        if (y >= room_ / 2) desired_cells_.emplace_back(x, y);
      }
  image_.assign(spec().obs_size(), 0);
  for (int y = 0; y < size_; ++y)
    for (int x = 0; x < size_; ++x) DrawCell(x, y, InRoom(x, y) ? kFloor : kOutside);
  background_ = image_;
}

bool Location2dEnv::InRoom(int x, int y) const {
  const int half = room_ / 2;
  return x >= 0 && y >= 0 && x < room_ && y < room_ && !(x >= half && y >= half);
}

void Location2dEnv::DrawCell(int x, int y, const uint8_t* rgb) {
  const int w = size_ * cell_px_;
  const int row0 = (size_ - 1 - y) * cell_px_;  // image row 0 is the top (largest y)
  for (int dy = 0; dy < cell_px_; ++dy) {
    uint8_t* px = &image_[((row0 + dy) * w + x * cell_px_) * 3];
    for (int dx = 0; dx < cell_px_; ++dx, px += 3) px[0] = rgb[0], px[1] = rgb[1], px[2] = rgb[2];
  }
}

void Location2dEnv::DoReset(Rng& rng) {
  std::copy(background_.begin(), background_.end(), image_.begin());
  const auto& cell = room_cells_[rng.UniformInt(room_cells_.size())];
  x_ = cell.first;
  y_ = cell.second;
  DrawCell(x_, y_, kAgent);
}

void Location2dEnv::DoStep(int action) {
  const int nx = x_ + kDx[action], ny = y_ + kDy[action];
  if (!InRoom(nx, ny)) return;  // walls block
  DrawCell(x_, y_, kFloor);
  x_ = nx;
  y_ = ny;
  DrawCell(x_, y_, kAgent);
}

void Location2dEnv::DoObserve(std::span<uint8_t> out) const { std::copy(image_.begin(), image_.end(), out.begin()); }

bool Location2dEnv::DoAchievedGoal(std::span<float> out) const {
  out[0] = static_cast<float>(x_) + 0.5f;
  out[1] = static_cast<float>(y_) + 0.5f;
  return true;
}

bool Location2dEnv::DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  return std::floor(achieved[0]) == std::floor(goal[0]) && std::floor(achieved[1]) == std::floor(goal[1]);
}

void Location2dEnv::UniformInCell(Rng& rng, const std::pair<int, int>& cell, std::span<float> out) const {
  // UniformF is in [0, 1): the point stays inside the cell.
  out[0] = static_cast<float>(cell.first) + rng.UniformF();
  out[1] = static_cast<float>(cell.second) + rng.UniformF();
}

// Oracle: a uniform point in a uniform room cell.
bool Location2dEnv::DoSampleValidGoal(Rng& rng, std::span<float> out) const {
  UniformInCell(rng, room_cells_[rng.UniformInt(room_cells_.size())], out);
  return true;
}

// Valid: a point in a room cell (every room cell is reachable within the step limit).
std::optional<bool> Location2dEnv::DoIsValidGoal(std::span<const float> goal) const {
  return InRoom(static_cast<int>(std::floor(goal[0])), static_cast<int>(std::floor(goal[1])));
}

// Desired: the upper arm of the L (y >= room/2), uniform.
void Location2dEnv::DoSampleDesiredGoal(Rng& rng, std::span<float> out) const {
  UniformInCell(rng, desired_cells_[rng.UniformInt(desired_cells_.size())], out);
}

// Eval: uniform over the room (the same law as the oracle, from the caller's eval stream).
void Location2dEnv::DoSampleEvalGoal(Rng& rng, std::span<float> out) const {
  UniformInCell(rng, room_cells_[rng.UniformInt(room_cells_.size())], out);
}

void Location2dEnv::Distances(int tx, int ty, std::vector<int>& dist) const {
  dist.assign(size_ * size_, -1);
  std::vector<int> queue;
  queue.reserve(size_ * size_);
  dist[ty * size_ + tx] = 0;
  queue.push_back(ty * size_ + tx);
  for (size_t head = 0; head < queue.size(); ++head) {
    const int cell = queue[head];
    const int x = cell % size_, y = cell / size_;
    for (int a = 0; a < 4; ++a) {
      const int nx = x + kDx[a], ny = y + kDy[a];
      if (!InRoom(nx, ny) || dist[ny * size_ + nx] >= 0) continue;
      dist[ny * size_ + nx] = dist[cell] + 1;
      queue.push_back(ny * size_ + nx);
    }
  }
}

int Location2dEnv::DistanceTo(int x, int y) const {
  if (!InRoom(x, y)) return -1;
  std::vector<int> dist;
  Distances(x, y, dist);
  return dist[y_ * size_ + x_];
}

int Location2dEnv::FirstActionTo(int x, int y) const {
  if (!InRoom(x, y) || (x == x_ && y == y_)) return -1;
  std::vector<int> dist;
  Distances(x, y, dist);
  const int here = dist[y_ * size_ + x_];
  for (int a = 0; a < 4; ++a) {
    const int nx = x_ + kDx[a], ny = y_ + kDy[a];
    if (InRoom(nx, ny) && dist[ny * size_ + nx] == here - 1) return a;
  }
  return -1;
}

namespace {

// The scripted expert (env/experts.h): BFS shortest path to the goal cell; on the goal cell
// before any step, a move into a wall if there is one (a no-op that scores), otherwise a step
// away.
Result<int> Location2dExpertAction(const Location2dEnv& env) {
  const int gx = static_cast<int>(std::floor(env.goal()[0]));
  const int gy = static_cast<int>(std::floor(env.goal()[1]));
  if (!env.InRoom(gx, gy)) return FailedPrecondition("location2d expert: the goal is outside the room");
  if (gx == env.agent_x() && gy == env.agent_y()) {
    for (int a = 0; a < 4; ++a)
      if (!env.InRoom(gx + kDx[a], gy + kDy[a])) return a;
    return 0;
  }
  const int d = env.DistanceTo(gx, gy);
  if (d < 0 || d > env.spec().max_steps - env.steps()) {
    return FailedPrecondition("location2d expert: the goal cell is too far for the remaining steps");
  }
  return env.FirstActionTo(gx, gy);
}

}  // namespace

// The factory and expert named by the registration in location2d_spec.cc (weak references there:
// env/env.h, "One registration per env").
Result<std::unique_ptr<Env>> MakeLocation2dEnv(const EnvParams& params) {
  SSC_ASSIGN_OR_RETURN(Location2dConfig config, Location2dConfig::FromParams(params));
  return std::unique_ptr<Env>(new Location2dEnv(config));
}

Result<int> Location2dExpert(const Env& env) { return Location2dExpertAction(EnvAs<Location2dEnv>(env)); }

}  // namespace ssc::env
