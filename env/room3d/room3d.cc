#include "env/room3d/room3d.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <cmath>
#include <deque>
#include <limits>

#include "common/base/check.h"

namespace ssc::env {
namespace {

using room3d::Action;
using room3d::World;
using Vec3 = std::array<float, 3>;

constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;

float Dist3(std::span<const float> a, std::span<const float> b) {
  float s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

float WrapAngle(float a) {
  while (a > kPi) a -= 2 * kPi;
  while (a < -kPi) a += 2 * kPi;
  return a;
}

}  // namespace

namespace {
// The paper's 8x8 patch at 72x96, scaled with the resolution so that it covers the same part of
// the field of view (at least one pixel).
Room3dEnv::Patches MakePatches(int height, int width) {
  Room3dEnv::Patches p;
  p.rows = std::max(1, static_cast<int>(std::lround(8.0 * height / 72.0)));
  p.cols = std::max(1, static_cast<int>(std::lround(8.0 * width / 96.0)));
  p.rows = std::min(p.rows, height);
  p.cols = std::min(p.cols, width);
  p.row0 = (height - p.rows) / 2;
  p.centre_col0 = (width - p.cols) / 2;
  // The pair's patches sit immediately left and right of the centre patch (env/README.md).
  p.left_col0 = std::max(0, p.centre_col0 - p.cols);
  p.right_col0 = std::min(width - p.cols, p.centre_col0 + p.cols);
  return p;
}
}  // namespace

Room3dEnv::Room3dEnv(const Room3dConfig& config, std::unique_ptr<room3d::Renderer> renderer)
    : Env(config.Spec()), config_(config), renderer_(std::move(renderer)) {
  SSC_CHECK(renderer_ != nullptr);
  SSC_CHECK_EQ(renderer_->height(), config.height);
  SSC_CHECK_EQ(renderer_->width(), config.width);
  patches_ = MakePatches(config.height, config.width);
  image_.assign(spec().obs_size(), 0);
}

const std::array<std::array<float, 3>, 12>& Room3dEnv::BrightColours() {
  // 3 primaries and 3 secondaries, each also moved 0.3 of the way toward the middle grey.
  static const std::array<std::array<float, 3>, 12> colours = [] {
    const std::array<std::array<float, 3>, 6> pure = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}, {0, 1, 1}, {1, 0, 1}}};
    std::array<std::array<float, 3>, 12> out{};
    for (int i = 0; i < 6; ++i) {
      out[i] = pure[i];
      for (int c = 0; c < 3; ++c) out[6 + i][c] = pure[i][c] + 0.3f * (0.5f - pure[i][c]);
    }
    return out;
  }();
  return colours;
}

std::array<float, 3> Room3dEnv::PillowTopColour(int i) const {
  const room3d::Box& box = world_.PillowBox(i);
  const auto normals = room3d::FaceNormals(box);
  const auto colours = room3d::FaceColours(box);
  int top = 0;
  for (int f = 1; f < 6; ++f)
    if (normals[f][2] > normals[top][2]) top = f;
  return colours[top];
}

namespace {
// The mean colour in [0, 1] of the patch of `image` (width w) at rows [row0, row0 + rows) and
// columns [col0, col0 + cols); returns whether every pixel of it equals the first (the patch lies
// inside one flat-shaded face).
bool PatchMean(const std::vector<uint8_t>& image, int w, int row0, int rows, int col0, int cols, float* out) {
  double sum[3] = {0, 0, 0};
  bool flat = true;
  const uint8_t* first = &image[(row0 * w + col0) * 3];
  for (int r = row0; r < row0 + rows; ++r)
    for (int c = col0; c < col0 + cols; ++c)
      for (int ch = 0; ch < 3; ++ch) {
        const uint8_t v = image[(r * w + c) * 3 + ch];
        sum[ch] += v;
        flat = flat && v == first[ch];
      }
  const double n = 255.0 * rows * cols;
  for (int ch = 0; ch < 3; ++ch) out[ch] = static_cast<float>(sum[ch] / n);
  return flat;
}
}  // namespace

void Room3dEnv::RenderFrame() {
  renderer_->Render(world_.scene(), image_);
  const Patches& p = patches_;
  PatchMean(image_, config_.width, p.row0, p.rows, p.centre_col0, p.cols, &patch_colours_[0]);
  PatchMean(image_, config_.width, p.row0, p.rows, p.left_col0, p.cols, &patch_colours_[3]);
  PatchMean(image_, config_.width, p.row0, p.rows, p.right_col0, p.cols, &patch_colours_[6]);
}

// Views are drawn with the yaw uniform and the pitch uniform in +-kViewPitch (the agent reaches
// +-80 degrees; beyond 45 the view is mostly floor or ceiling). A view whose colour the centre
// already shows is refused, so the goal always asks for a turn or a look.
bool Room3dEnv::SampleViewGoal(Rng& rng, std::span<float> out) const {
  constexpr int kTries = 64;
  constexpr float kViewPitch = 45.0f * kDeg;
  room3d::Scene scene = world_.scene();
  view_.resize(image_.size());
  const Patches& p = patches_;
  const std::span<const float> now(patch_colours_.data() + (config_.pair() ? 3 : 0), out.size());
  for (int t = 0; t < kTries; ++t) {
    scene.camera.yaw = static_cast<float>(rng.Uniform(-kPi, kPi));
    scene.camera.pitch = static_cast<float>(rng.Uniform(-kViewPitch, kViewPitch));
    renderer_->Render(scene, view_);
    const bool flat = config_.pair()
                          ? PatchMean(view_, config_.width, p.row0, p.rows, p.left_col0, p.cols, &out[0]) &&
                                PatchMean(view_, config_.width, p.row0, p.rows, p.right_col0, p.cols, &out[3])
                          : PatchMean(view_, config_.width, p.row0, p.rows, p.centre_col0, p.cols, &out[0]);
    if (flat && !DoGoalMatches(now, out)) return true;
  }
  return false;
}

void Room3dEnv::RenderTopDown(std::span<uint8_t> out) const {
  // The bounding box with a margin, widened along the image's longer side to keep the aspect.
  const float c = room3d::kRoomSize / 2, r = c + 0.2f;
  const float aspect = static_cast<float>(config_.width) / static_cast<float>(config_.height);
  const float hx = aspect >= 1 ? r * aspect : r, hy = aspect >= 1 ? r : r / aspect;
  renderer_->RenderTopDown(world_.scene(), c - hx, c + hx, c - hy, c + hy, room3d::kWallHeight - 0.1f, out);
}

void Room3dEnv::DoReset(Rng& rng) {
  ++reset_count_;
  world_.Reset(rng, {config_.pillows, config_.shelves, config_.recoloured()});
  RenderFrame();
}

void Room3dEnv::DoStep(int action) {
  world_.Act(action);
  RenderFrame();
}

void Room3dEnv::DoObserve(std::span<uint8_t> out) const { std::copy(image_.begin(), image_.end(), out.begin()); }

bool Room3dEnv::DoAchievedGoal(std::span<float> out) const {
  if (config_.location()) {
    out[0] = world_.agent().x;
    out[1] = world_.agent().y;
  } else if (config_.pair()) {
    std::copy(patch_colours_.begin() + 3, patch_colours_.end(), out.begin());
  } else {
    std::copy(patch_colours_.begin(), patch_colours_.begin() + 3, out.begin());
  }
  return true;
}

bool Room3dEnv::DoGoalMatches(std::span<const float> achieved, std::span<const float> goal) const {
  if (config_.location()) return std::hypot(achieved[0] - goal[0], achieved[1] - goal[1]) <= config_.location_radius;
  for (size_t k = 0; k < goal.size(); k += 3) {
    if (Dist3(achieved.subspan(k, 3), goal.subspan(k, 3)) > config_.epsilon) return false;
  }
  return true;
}

namespace {

// The expert's floor plan: 0.1 m cells over the bounding box; a cell is free when the agent's
// disc (plus 5 cm) centred there clears the walls, the furniture and the resting pillows.
class Grid {
 public:
  static constexpr float kCell = 0.1f;
  static constexpr int kN = static_cast<int>(room3d::kRoomSize / kCell);

  explicit Grid(const World& world) : free_(kN * kN, false) {
    const float r = room3d::kAgentRadius + 0.05f;
    std::vector<room3d::Rect> obstacles = world.furniture_footprints();
    for (int i = 0; i < world.num_pillows(); ++i) {
      if (i == world.held()) continue;
      const room3d::Box& b = world.PillowBox(i);
      const auto half = AabbHalfOf(b);
      obstacles.push_back({b.center[0] - half[0], b.center[1] - half[1], b.center[0] + half[0], b.center[1] + half[1]});
    }
    for (int iy = 0; iy < kN; ++iy)
      for (int ix = 0; ix < kN; ++ix) {
        const float x = (ix + 0.5f) * kCell, y = (iy + 0.5f) * kCell;
        bool ok = World::InRoom(x, y, r);
        for (const room3d::Rect& o : obstacles) {
          if (!ok) break;
          const float dx = std::max({o.x0 - x, 0.0f, x - o.x1}), dy = std::max({o.y0 - y, 0.0f, y - o.y1});
          ok = dx * dx + dy * dy > r * r;
        }
        free_[iy * kN + ix] = ok;
      }
  }

  static std::array<float, 3> AabbHalfOf(const room3d::Box& b) {
    const auto n = room3d::FaceNormals(b);  // +x, -x, +y, -y, +z, -z of the box frame
    std::array<float, 3> e{};
    for (int r = 0; r < 3; ++r)
      e[r] = std::abs(n[0][r]) * b.half_extents[0] + std::abs(n[2][r]) * b.half_extents[1] +
             std::abs(n[4][r]) * b.half_extents[2];
    return e;
  }

  static int Index(float x, float y) {
    const int ix = std::clamp(static_cast<int>(x / kCell), 0, kN - 1), iy = std::clamp(static_cast<int>(y / kCell), 0, kN - 1);
    return iy * kN + ix;
  }
  static float CX(int cell) { return (cell % kN + 0.5f) * kCell; }
  static float CY(int cell) { return (cell / kN + 0.5f) * kCell; }
  bool Free(int cell) const { return free_[cell]; }

  // BFS distances (in cells, 8-connected) from every target cell over free cells; -1 unreached.
  std::vector<int> DistancesFrom(const std::vector<int>& targets) const {
    std::vector<int> dist(kN * kN, -1);
    std::deque<int> queue;
    for (int t : targets)
      if (free_[t] && dist[t] < 0) dist[t] = 0, queue.push_back(t);
    while (!queue.empty()) {
      const int c = queue.front();
      queue.pop_front();
      const int cx = c % kN, cy = c / kN;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = cx + dx, ny = cy + dy;
          if ((dx == 0 && dy == 0) || nx < 0 || ny < 0 || nx >= kN || ny >= kN) continue;
          const int n = ny * kN + nx;
          // A diagonal step needs both of its side cells free (no corner cutting).
          if (!free_[n] || dist[n] >= 0 || !free_[cy * kN + nx] || !free_[ny * kN + cx]) continue;
          dist[n] = dist[c] + 1;
          queue.push_back(n);
        }
    }
    return dist;
  }

  bool LineFree(float x0, float y0, float x1, float y1) const {
    const float len = std::hypot(x1 - x0, y1 - y0);
    const int n = std::max(1, static_cast<int>(len / 0.04f));
    for (int i = 0; i <= n; ++i) {
      const float t = static_cast<float>(i) / n;
      if (!free_[Index(x0 + t * (x1 - x0), y0 + t * (y1 - y0))]) return false;
    }
    return true;
  }

 private:
  std::vector<bool> free_;
};

// The turn action that reduces a heading error `err` (radians, positive = target to the left).
int TurnToward(float err) {
  const float deg = std::abs(err) / kDeg;
  if (err > 0) return deg > 12 ? room3d::kTurnLeftLarge : deg > 4 ? room3d::kTurnLeft : room3d::kTurnLeftSmall;
  return deg > 12 ? room3d::kTurnRightLarge : deg > 4 ? room3d::kTurnRight : room3d::kTurnRightSmall;
}

int LookToward(float err) {
  const float deg = std::abs(err) / kDeg;
  if (err > 0) return deg > 4 ? room3d::kLookUp : room3d::kLookUpSmall;
  return deg > 4 ? room3d::kLookDown : room3d::kLookDownSmall;
}

// Yaw and pitch from the eye to point p.
std::pair<float, float> AimAt(const World& world, const Vec3& p) {
  const Vec3 eye = world.Eye();
  const float dx = p[0] - eye[0], dy = p[1] - eye[1], dz = p[2] - eye[2];
  return {std::atan2(dy, dx), std::atan2(dz, std::hypot(dx, dy))};
}

// The next action toward the nearest of `targets` (cells), or -1 when the agent is on one.
// FailedPrecondition when none is reachable.
Result<int> NavigateTo(const World& world, const Grid& grid, const std::vector<int>& targets) {
  const std::vector<int> dist = grid.DistancesFrom(targets);
  const room3d::Agent& a = world.agent();
  // Start from the best reached cell within 0.3 m (the agent's own cell may be unfree: the
  // plan's margin is larger than the body).
  int start = -1;
  float best = std::numeric_limits<float>::max();
  for (int dy = -3; dy <= 3; ++dy)
    for (int dx = -3; dx <= 3; ++dx) {
      const int c = Grid::Index(a.x + dx * Grid::kCell, a.y + dy * Grid::kCell);
      if (dist[c] < 0) continue;
      const float cost = dist[c] * Grid::kCell + 2 * std::hypot(Grid::CX(c) - a.x, Grid::CY(c) - a.y);
      if (cost < best) best = cost, start = c;
    }
  if (start < 0) return FailedPrecondition("room3d expert: no path to the target");
  if (dist[start] == 0 && std::hypot(Grid::CX(start) - a.x, Grid::CY(start) - a.y) < 0.08f) return -1;
  // The farthest cell down the distance field still in straight sight: the waypoint.
  int wp = start, c = start;
  for (int k = 0; k < 10 && dist[c] > 0; ++k) {
    int next = c;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = c % Grid::kN + dx, ny = c / Grid::kN + dy;
        if (nx < 0 || ny < 0 || nx >= Grid::kN || ny >= Grid::kN) continue;
        const int n = ny * Grid::kN + nx;
        if (dist[n] >= 0 && dist[n] < dist[next]) next = n;
      }
    if (next == c) break;
    c = next;
    if (grid.LineFree(a.x, a.y, Grid::CX(c), Grid::CY(c))) wp = c;
  }
  const float tx = Grid::CX(wp) - a.x, ty = Grid::CY(wp) - a.y;
  const float d = std::hypot(tx, ty);
  if (d < 0.03f) return dist[wp] == 0 ? -1 : room3d::kForwardSlow;
  const float err = WrapAngle(std::atan2(ty, tx) - a.yaw);
  if (std::abs(err) > 25 * kDeg) return TurnToward(err);
  if (std::abs(err) > 5 * kDeg) return err > 0 ? room3d::kForwardTurnLeft : room3d::kForwardTurnRight;
  return d > 0.3f ? room3d::kForwardFast : d > 0.12f ? room3d::kForward : room3d::kForwardSlow;
}

// The cells whose centre lies within `radius` of (x, y).
std::vector<int> CellsNear(float x, float y, float radius) {
  std::vector<int> out;
  for (int c = 0; c < Grid::kN * Grid::kN; ++c)
    if (std::hypot(Grid::CX(c) - x, Grid::CY(c) - y) <= radius) out.push_back(c);
  return out;
}

// Where to stand to grab pillow `target`: free cells kMinApproach..kMaxApproach from it whose eye
// point sees it first.
// The far bound keeps a floor pillow's centre within the grab reach (1.6 m) from the eye.
constexpr float kMinApproach = 0.35f, kMaxApproach = 1.0f;
std::vector<int> ApproachCells(const World& world, const Grid& grid, int target) {
  const room3d::Box& box = world.PillowBox(target);
  std::vector<int> targets;
  for (int c : CellsNear(box.center[0], box.center[1], kMaxApproach)) {
    if (!grid.Free(c)) continue;
    const float cx = Grid::CX(c), cy = Grid::CY(c);
    if (std::hypot(cx - box.center[0], cy - box.center[1]) < kMinApproach) continue;
    // In sight of the centre and of points 3 cm above and below it, so that a pillow settling
    // by millimetres does not hide it from a spot chosen a step before.
    bool seen = true;
    for (float dz : {0.0f, 0.03f, -0.03f}) {
      seen = seen && world.FirstPillowOnRay({cx, cy, room3d::kEyeHeight}, {box.center[0], box.center[1], box.center[2] + dz}) == target;
    }
    if (seen) targets.push_back(c);
  }
  return targets;
}

// Walk to where pillow `target` is in reach and in sight, aim at it and grab it.
Result<int> FetchPillow(const Room3dEnv& env, int target) {
  const World& world = env.world();
  if (world.held() >= 0) {
    // Holding another one: let it go, out of any furniture first.
    return world.HeldPenetratesStatic() ? room3d::kTurnLeftLarge : room3d::kRelease;
  }
  const room3d::Box& box = world.PillowBox(target);
  const room3d::Agent& a = world.agent();
  const float dh = std::hypot(box.center[0] - a.x, box.center[1] - a.y);
  if (dh >= kMinApproach - 0.05f && dh <= kMaxApproach + 0.05f && world.FirstPillowOnRay(world.Eye(), box.center) == target) {
    const auto [yaw, pitch] = AimAt(world, box.center);
    const float yaw_err = WrapAngle(yaw - a.yaw), pitch_err = pitch - a.pitch;
    if (world.CentrePillow() == target && std::abs(yaw_err) < 6 * kDeg && std::abs(pitch_err) < 6 * kDeg) {
      return room3d::kGrab;
    }
    if (std::abs(yaw_err) > 1.5f * kDeg) return TurnToward(yaw_err);
    if (std::abs(pitch_err) > 1.5f * kDeg) return LookToward(pitch_err);
    return room3d::kGrab;
  }
  const Grid grid(world);
  const std::vector<int> targets = ApproachCells(world, grid, target);
  if (targets.empty()) {
    char where[96];
    std::snprintf(where, sizeof where, " (pillow %d at %.2f, %.2f, %.2f)", target, box.center[0], box.center[1], box.center[2]);
    return FailedPrecondition(std::string("room3d expert: pillow out of reach from every free spot") + where);
  }
  SSC_ASSIGN_OR_RETURN(int action, NavigateTo(world, grid, targets));
  if (action >= 0) return action;
  // On a target cell but without a clear sight from the exact position: go to the cell's centre
  // (whose sight was checked) in slow steps.
  int nearest = targets.front();
  for (int c : targets)
    if (std::hypot(Grid::CX(c) - a.x, Grid::CY(c) - a.y) < std::hypot(Grid::CX(nearest) - a.x, Grid::CY(nearest) - a.y))
      nearest = c;
  const float ex = Grid::CX(nearest) - a.x, ey = Grid::CY(nearest) - a.y;
  const float c = std::cos(a.yaw), s = std::sin(a.yaw);
  const float ef = ex * c + ey * s, el = -ex * s + ey * c;
  if (std::abs(el) > 0.013f && std::abs(el) >= std::abs(ef)) return el > 0 ? room3d::kLeftSlow : room3d::kRightSlow;
  if (std::abs(ef) > 0.013f) return ef > 0 ? room3d::kForwardSlow : room3d::kBackSlow;
  return TurnToward(WrapAngle(std::atan2(box.center[1] - a.y, box.center[0] - a.x) - a.yaw));
}

// Single colour: hold the pillow whose top shows the goal colour and look down onto its top.
Result<int> ShowTop(const Room3dEnv& env, int target) {
  const World& world = env.world();
  if (world.held() != target) return FetchPillow(env, target);
  constexpr float kHold = 0.8f, kPitch = -75 * kDeg;
  if (world.hold_distance() > kHold + 0.03f) return room3d::kHeldCloser;
  if (world.hold_distance() < kHold - 0.03f) return room3d::kHeldFarther;
  const float pitch_err = kPitch - world.agent().pitch;
  if (std::abs(pitch_err) > 1.5f * kDeg) return LookToward(pitch_err);
  // Kept on the view ray and nothing between the eye and it; else turn to open space.
  const room3d::Box& box = world.PillowBox(target);
  if (world.held_clamped() || world.FirstPillowOnRay(world.Eye(), box.center) != target) return room3d::kTurnLeftLarge;
  return room3d::kTurnLeftSmall;  // in place: the patch shows the top (the step's check scores it)
}

// The pillow to show for a goal colour: among those whose top is within `tolerance` of it, the
// held one, else the one nearest in colour the expert can reach; -1 if none.
int PillowShowing(const Room3dEnv& env, std::span<const float> goal, float tolerance, int exclude = -1) {
  const World& world = env.world();
  std::vector<std::pair<float, int>> candidates;
  for (int i = 0; i < world.num_pillows(); ++i) {
    const float d = Dist3(env.PillowTopColour(i), goal);
    if (d <= tolerance && i != exclude) candidates.emplace_back(d, i);
  }
  std::sort(candidates.begin(), candidates.end());
  if (candidates.size() == 1) return candidates.front().second;
  for (const auto& [d, i] : candidates)
    if (world.held() == i) return i;
  const std::vector<int> reachable = env.ReachablePillows();
  for (const auto& [d, i] : candidates)
    if (std::find(reachable.begin(), reachable.end(), i) != reachable.end()) return i;
  return candidates.empty() ? -1 : candidates.front().second;
}

bool OnFloorUpright(const World& world, int i) {
  const room3d::Box& b = world.PillowBox(i);
  const auto n = room3d::FaceNormals(b);
  return world.held() != i && b.center[2] < b.half_extents[2] + 0.03f && n[4][2] > 0.999f;
}

struct Placement {
  Vec3 drop;         // where the mover's centre goes
  float sx, sy;      // where the agent stands to lower it there
};

// Where the mover can go beside the anchor: along +-x or +-y from the anchor, 3 cm apart, on
// the side that puts `left` on the left as seen along f (u, from left to right, turned 90
// degrees left); the drop spot must be clear of furniture and pillows, and both the standing
// spot (0.43 m before the drop along f) and the viewer's spot free.
std::vector<Placement> PlacementsBeside(const World& world, const Grid& grid, int mover, int anchor, bool mover_left) {
  constexpr float kGap = 0.03f;
  const room3d::Box& nb = world.PillowBox(anchor);
  const room3d::Box& mb = world.PillowBox(mover);
  const auto ne = Grid::AabbHalfOf(nb), me = Grid::AabbHalfOf(mb);
  std::vector<Placement> out;
  for (const auto& u : {std::array<float, 2>{1, 0}, {0, 1}, {-1, 0}, {0, -1}}) {
    const float eu_n = std::abs(u[0]) * ne[0] + std::abs(u[1]) * ne[1];
    const float eu_m = std::abs(u[0]) * me[0] + std::abs(u[1]) * me[1];
    const float k = (mover_left ? -1.0f : 1.0f) * (eu_n + eu_m + kGap);
    const Vec3 drop = {nb.center[0] + u[0] * k, nb.center[1] + u[1] * k, me[2] + 0.005f};
    if (!World::InRoom(drop[0], drop[1], std::max(me[0], me[1]) + 0.05f)) continue;
    const room3d::Rect r{drop[0] - me[0], drop[1] - me[1], drop[0] + me[0], drop[1] + me[1]};
    bool free = true;
    for (const room3d::Rect& fp : world.furniture_footprints()) free = free && !r.Overlaps(fp, 0.03f);
    for (int i = 0; i < world.num_pillows(); ++i) {
      if (i == mover || i == anchor) continue;
      const auto& b = world.PillowBox(i);
      const auto e = Grid::AabbHalfOf(b);
      free = free && !r.Overlaps({b.center[0] - e[0], b.center[1] - e[1], b.center[0] + e[0], b.center[1] + e[1]}, 0.03f);
    }
    if (!free) continue;
    const float fx = -u[1], fy = u[0];
    const float sx = drop[0] - fx * 0.43f, sy = drop[1] - fy * 0.43f;
    // The gap's centre and the viewer 0.45 m back from it.
    const float g = (mover_left ? 1.0f : -1.0f) * (eu_m + kGap / 2);
    const float vx = drop[0] + u[0] * g - fx * 0.45f, vy = drop[1] + u[1] * g - fy * 0.45f;
    if (!grid.Free(Grid::Index(sx, sy)) || !grid.Free(Grid::Index(vx, vy))) continue;
    out.push_back({drop, sx, sy});
  }
  return out;
}

// The pair: one pillow carried beside the other (the anchor, resting on the floor), then a look
// at the gap between their tops, `left` on the left. The patches sit one patch-width either side
// of the centre (env/README.md), so the gap may be a few centimetres.
Result<int> ShowPair(const Room3dEnv& env, int left, int right) {
  const World& world = env.world();
  const room3d::Agent& a = world.agent();
  // Already side by side along some axis? Then look between them.
  if (world.held() < 0 && OnFloorUpright(world, left) && OnFloorUpright(world, right)) {
    const room3d::Box& lb = world.PillowBox(left);
    const room3d::Box& rb = world.PillowBox(right);
    const auto le = Grid::AabbHalfOf(lb), re = Grid::AabbHalfOf(rb);
    for (const auto& u : {std::array<float, 2>{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
      const float sep = (rb.center[0] - lb.center[0]) * u[0] + (rb.center[1] - lb.center[1]) * u[1];
      const float eu_l = std::abs(u[0]) * le[0] + std::abs(u[1]) * le[1];
      const float eu_r = std::abs(u[0]) * re[0] + std::abs(u[1]) * re[1];
      const float gap = sep - eu_l - eu_r;
      const float fx = -u[1], fy = u[0];  // the view direction: u turned left
      const float off = (rb.center[0] - lb.center[0]) * fx + (rb.center[1] - lb.center[1]) * fy;
      if (gap < -0.01f || gap > 0.08f || std::abs(off) > 0.05f) continue;
      // The point between them, halfway along f, on top.
      const float mid = eu_l + gap / 2;
      const Vec3 m = {lb.center[0] + u[0] * mid + fx * off / 2, lb.center[1] + u[1] * mid + fy * off / 2,
                      (lb.center[2] + le[2] + rb.center[2] + re[2]) / 2};
      const float sx = m[0] - fx * 0.45f, sy = m[1] - fy * 0.45f;
      if (std::hypot(sx - a.x, sy - a.y) > 0.1f) {
        const Grid grid(world);
        SSC_ASSIGN_OR_RETURN(int action, NavigateTo(world, grid, CellsNear(sx, sy, 0.07f)));
        if (action >= 0) return action;
        const float ex = sx - a.x, ey = sy - a.y;  // the last centimetres, in the agent's frame
        const float c = std::cos(a.yaw), s = std::sin(a.yaw);
        const float ef = ex * c + ey * s, el = -ex * s + ey * c;
        if (std::abs(el) > std::abs(ef)) return el > 0 ? room3d::kLeftSlow : room3d::kRightSlow;
        return ef > 0 ? room3d::kForwardSlow : room3d::kBackSlow;
      }
      const auto [yaw, pitch] = AimAt(world, m);
      const float yaw_err = WrapAngle(yaw - a.yaw), pitch_err = pitch - a.pitch;
      if (std::abs(yaw_err) > 1.5f * kDeg) return TurnToward(yaw_err);
      if (std::abs(pitch_err) > 1.5f * kDeg) return LookToward(pitch_err);
      return room3d::kNoop;  // aimed: the step's check scores it
    }
  }

  // Which one moves: the held one if either is; else the left one beside a right one on the
  // floor, else the right one beside a left one on the floor.
  const Grid grid(world);
  int mover = -1, anchor = -1;
  std::vector<Placement> options;
  if (world.held() == left || world.held() == right) {
    mover = world.held();
    anchor = mover == left ? right : left;
    if (OnFloorUpright(world, anchor)) options = PlacementsBeside(world, grid, mover, anchor, mover == left);
  } else {
    for (const auto& [m, n] : {std::pair{left, right}, std::pair{right, left}}) {
      if (!OnFloorUpright(world, n)) continue;
      options = PlacementsBeside(world, grid, m, n, m == left);
      if (!options.empty()) {
        mover = m, anchor = n;
        break;
      }
    }
  }
  if (options.empty()) return FailedPrecondition("room3d expert: no free spot beside a pillow on the floor");
  if (world.held() != mover) return FetchPillow(env, mover);
  const room3d::Box& mb = world.PillowBox(mover);
  // Its sides along x and y (it may have been turned), by 45-degree spins.
  const auto n = room3d::FaceNormals(mb);
  if (std::abs(n[0][0]) < 0.999f && std::abs(n[0][1]) < 0.999f) return room3d::kSpinHeldLeftLarge;
  const Placement& o = options.front();
  constexpr float kCarryPitch = -35 * kDeg, kDropPitch = -70 * kDeg, kDropHold = 1.25f;
  // Carry it high (above the other pillows) to the standing spot. Once lowering (looking down
  // past -50 degrees) near the spot, stay there: the fine steps below move the agent a little.
  const float to_spot = std::hypot(o.sx - a.x, o.sy - a.y);
  if (!(a.pitch < -50 * kDeg && to_spot < 0.25f)) {
    SSC_ASSIGN_OR_RETURN(int action, NavigateTo(world, grid, CellsNear(o.sx, o.sy, 0.08f)));
    if (action >= 0) {
      if (a.pitch - kCarryPitch > 4 * kDeg) return room3d::kLookDown;
      if (kCarryPitch - a.pitch > 4 * kDeg) return room3d::kLookUp;
      return action;
    }
  }
  const float face_err = WrapAngle(std::atan2(o.drop[1] - a.y, o.drop[0] - a.x) - a.yaw);
  if (std::abs(face_err) > 5 * kDeg) return TurnToward(face_err);
  if (world.hold_distance() < kDropHold - 0.03f) return room3d::kHeldFarther;
  if (world.hold_distance() > kDropHold + 0.03f) return room3d::kHeldCloser;
  if (std::abs(kDropPitch - a.pitch) > 1.5f * kDeg) return LookToward(kDropPitch - a.pitch);
  // Fine placement: the held pillow's actual position against the drop spot, in the agent's frame.
  const float ex = o.drop[0] - mb.center[0], ey = o.drop[1] - mb.center[1];
  const float c = std::cos(a.yaw), s = std::sin(a.yaw);
  const float ef = ex * c + ey * s, el = -ex * s + ey * c;
  if (std::abs(el) > 0.015f) return el > 0 ? room3d::kLeftSlow : room3d::kRightSlow;
  if (std::abs(ef) > 0.015f) return ef > 0 ? room3d::kForwardSlow : room3d::kBackSlow;
  return room3d::kRelease;
}

Result<int> Room3dExpertAction(const Room3dEnv& env) {
  const Room3dConfig& cfg = env.config();
  const World& world = env.world();
  const std::span<const float> goal = env.goal();
  if (cfg.location()) {
    const room3d::Agent& a = world.agent();
    if (std::hypot(a.x - goal[0], a.y - goal[1]) <= cfg.location_radius - 0.02f) return room3d::kNoop;
    const Grid grid(world);
    std::vector<int> targets;
    for (int c : CellsNear(goal[0], goal[1], cfg.location_radius - 0.07f))
      if (grid.Free(c)) targets.push_back(c);
    if (targets.empty()) return FailedPrecondition("room3d expert: no free floor within the radius of the goal");
    SSC_ASSIGN_OR_RETURN(int action, NavigateTo(world, grid, targets));
    return action >= 0 ? action : room3d::kNoop;
  }
  const float tolerance = cfg.epsilon * 0.8f;
  if (!cfg.pair()) {
    const int target = PillowShowing(env, goal, tolerance);
    if (target < 0) return FailedPrecondition("room3d expert: no pillow top shows the goal colour");
    return ShowTop(env, target);
  }
  const int left = PillowShowing(env, goal.subspan(0, 3), tolerance);
  const int right = PillowShowing(env, goal.subspan(3, 3), tolerance, left);
  if (left < 0 || right < 0) return FailedPrecondition("room3d expert: no two pillow tops show the goal colours");
  return ShowPair(env, left, right);
}

}  // namespace

std::vector<int> Room3dEnv::ReachablePillows() const {
  if (reachable_key_ == std::pair{reset_count_, steps()}) return reachable_;
  const Grid grid(world_);
  reachable_.clear();
  const room3d::Agent& a = world_.agent();
  for (int i = 0; i < world_.num_pillows(); ++i) {
    const std::vector<int> dist = grid.DistancesFrom(ApproachCells(world_, grid, i));
    bool reached = false;
    for (int dy = -3; dy <= 3 && !reached; ++dy)
      for (int dx = -3; dx <= 3 && !reached; ++dx)
        reached = dist[Grid::Index(a.x + dx * Grid::kCell, a.y + dy * Grid::kCell)] >= 0;
    if (reached) reachable_.push_back(i);
  }
  reachable_key_ = {reset_count_, steps()};
  return reachable_;
}

// Oracle: colour tasks - the top of a uniform pillow the expert can walk to and grab (pair: two
// distinct pillows, at least one resting on the floor, in either order) as the renderer shades
// it: colours this episode's room shows and the experts can bring to the patches. A share
// oracle_views of them is instead a whole face seen from the agent's place (SampleViewGoal; the
// pillows' rule only when 64 views found none: a wall or the floor fills most views, so this is
// rare). Location: a
// uniform free floor cell's centre (the expert's plan), jittered within the cell.
bool Room3dEnv::DoSampleValidGoal(Rng& rng, std::span<float> out) const {
  if (config_.location()) {
    const Grid grid(world_);
    std::vector<int> cells;
    for (int c = 0; c < Grid::kN * Grid::kN; ++c)
      if (grid.Free(c)) cells.push_back(c);
    if (cells.empty()) return false;
    const int c = cells[rng.UniformInt(cells.size())];
    out[0] = Grid::CX(c) + (rng.UniformF() - 0.5f) * Grid::kCell;
    out[1] = Grid::CY(c) + (rng.UniformF() - 0.5f) * Grid::kCell;
    return true;
  }
  if (config_.oracle_views > 0 && rng.Uniform() < config_.oracle_views && SampleViewGoal(rng, out)) return true;
  // The pillows the expert can fetch; in the rare room where it can fetch none (or, for a pair,
  // not two with one on the floor), every pillow: their colours are still in the room, and an
  // actor's oracle must always have a goal.
  std::vector<int> pillows = ReachablePillows();
  std::vector<int> floor;
  for (int i : pillows)
    if (OnFloorUpright(world_, i)) floor.push_back(i);
  if (pillows.empty() || (config_.pair() && (floor.empty() || pillows.size() < 2))) {
    pillows.clear();
    floor.clear();
    for (int i = 0; i < world_.num_pillows(); ++i) {
      pillows.push_back(i);
      if (OnFloorUpright(world_, i)) floor.push_back(i);
    }
    if (floor.empty()) floor = pillows;
  }
  const int n = static_cast<int>(pillows.size());
  if (!config_.pair()) {
    const auto c = PillowTopColour(pillows[rng.UniformInt(n)]);
    std::copy(c.begin(), c.end(), out.begin());
    return true;
  }
  const int anchor = floor[rng.UniformInt(floor.size())];
  int other = anchor;  // a lone pillow pairs with itself
  while (n > 1 && other == anchor) other = pillows[rng.UniformInt(n)];
  const bool anchor_left = rng.UniformInt(2) == 1;
  const auto l = PillowTopColour(anchor_left ? anchor : other), r = PillowTopColour(anchor_left ? other : anchor);
  std::copy(l.begin(), l.end(), out.begin());
  std::copy(r.begin(), r.end(), out.begin() + 3);
  return true;
}

// Colours: a patch's mean mixes whatever it sees, so which colours are reachable is not known
// in closed form. Location: some free floor cell within the radius is reachable.
std::optional<bool> Room3dEnv::DoIsValidGoal(std::span<const float> goal) const {
  if (!config_.location()) return std::nullopt;
  const Grid grid(world_);
  std::vector<int> targets;
  for (int c : CellsNear(goal[0], goal[1], config_.location_radius - 0.07f))
    if (grid.Free(c)) targets.push_back(c);
  if (targets.empty()) return false;
  const std::vector<int> dist = grid.DistancesFrom(targets);
  const room3d::Agent& a = world_.agent();
  for (int dy = -2; dy <= 2; ++dy)
    for (int dx = -2; dx <= 2; ++dx)
      if (dist[Grid::Index(a.x + dx * Grid::kCell, a.y + dy * Grid::kCell)] >= 0) return true;
  return false;
}

// Desired: one of the 12 bright colours per patch (pair: two, drawn independently); location:
// a uniform point in the upper arm of the L, as location2d's.
void Room3dEnv::DoSampleDesiredGoal(Rng& rng, std::span<float> out) const {
  if (config_.location()) {
    out[0] = static_cast<float>(rng.Uniform(0, room3d::kRoomHalf));
    out[1] = static_cast<float>(rng.Uniform(room3d::kRoomHalf, room3d::kRoomSize));
    return;
  }
  for (size_t k = 0; k < out.size(); k += 3) {
    const auto& c = BrightColours()[rng.UniformInt(12)];
    std::copy(c.begin(), c.end(), out.begin() + k);
  }
}

// Eval: uniform over the goal space.
void Room3dEnv::DoSampleEvalGoal(Rng& rng, std::span<float> out) const {
  for (int i = 0; i < spec().goal.dim; ++i) {
    out[i] = static_cast<float>(rng.Uniform(spec().goal.low[i], spec().goal.high[i]));
  }
}

// The factory and expert named by the registration in room3d_spec.cc.
Result<std::unique_ptr<Env>> MakeRoom3dEnv(const EnvParams& params) {
  SSC_ASSIGN_OR_RETURN(Room3dConfig config, Room3dConfig::FromParams(params));
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<room3d::Renderer> renderer, room3d::Renderer::Create(config.height, config.width));
  return std::unique_ptr<Env>(new Room3dEnv(config, std::move(renderer)));
}

Result<int> Room3dExpert(const Env& env) { return Room3dExpertAction(EnvAs<Room3dEnv>(env)); }

}  // namespace ssc::env
