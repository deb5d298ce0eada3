// The 3D room's world (paper appendix B.3) without pixels: the L-shaped room, its furniture and
// pillows in Bullet, the agent and what it holds, the 45 actions. room3d.h renders it and turns
// it into the tasks. Bullet stays inside room3d_world.cc (only forward declarations here), so a
// user of this header needs neither Bullet's headers nor BT_USE_DOUBLE_PRECISION.
//
// World frame as the renderer's (env/room3d/render/render.h): x east, y north, z up, metres.
// The room is the square [0, 6]^2 minus its upper-right quadrant (x >= 3 and y >= 3), walls
// 2.4 m high.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "common/base/rng.h"
#include "env/room3d/render/render.h"

class btCollisionObject;
class btCollisionShape;
class btConvexShape;
class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btSequentialImpulseConstraintSolver;
class btDiscreteDynamicsWorld;
class btRigidBody;
class btMotionState;

namespace ssc::env::room3d {

inline constexpr float kRoomSize = 6.0f;    // the bounding box's side
inline constexpr float kRoomHalf = 3.0f;    // the L's arms are kRoomHalf wide
inline constexpr float kWallHeight = 2.4f;  // floor at z = 0, ceiling at z = kWallHeight
inline constexpr float kAgentRadius = 0.15f;
inline constexpr float kEyeHeight = 1.2f;
inline constexpr float kGrabReach = 1.6f;  // the grab ray's length from the eye
inline constexpr float kMinHold = 0.5f, kMaxHold = 1.5f;  // hold distance from the eye
inline constexpr float kMaxPitchDegrees = 80.0f;
inline constexpr float kVerticalFovDegrees = 60.0f;
inline constexpr int kActionsPerSecond = 15;  // paper B.3
inline constexpr int kSubstepsPerAction = 4;  // fixed physics step 1/60 s

// The 45 actions (env/README.md, room3d: the table with speeds and angles).
enum Action : int {
  kNoop = 0,
  kForwardSlow, kForward, kForwardFast, kBackSlow, kBack, kBackFast,      // 1..6
  kLeftSlow, kLeft, kLeftFast, kRightSlow, kRight, kRightFast,            // 7..12 (strafe)
  kTurnLeftSmall, kTurnLeft, kTurnLeftLarge,                              // 13..15
  kTurnRightSmall, kTurnRight, kTurnRightLarge,                           // 16..18
  kLookUpSmall, kLookUp, kLookDownSmall, kLookDown,                       // 19..22
  kForwardTurnLeft, kForwardTurnRight, kForwardTurnLeftLarge, kForwardTurnRightLarge,  // 23..26
  kBackTurnLeft, kBackTurnRight, kBackTurnLeftLarge, kBackTurnRightLarge,              // 27..30
  kGrab, kRelease,                                                        // 31, 32
  kRollHeldLeft, kRollHeldRight, kTiltHeldUp, kTiltHeldDown, kSpinHeldLeft, kSpinHeldRight,  // 33..38
  kHeldCloser, kHeldFarther,                                              // 39, 40
  kSpinHeldLeftLarge, kSpinHeldRightLarge, kTiltHeldUpLarge, kTiltHeldDownLarge,       // 41..44
  kNumActions
};
static_assert(kNumActions == 45);

// What one action does: a move in the agent's frame (metres per step), a turn and a look
// (degrees per step, positive = left / up), or one of the object operations.
struct ActionEffect {
  float forward = 0, left = 0, turn = 0, look = 0;
  enum Op { kNone, kGrabOp, kReleaseOp, kRotateOp, kDistanceOp } op = kNone;
  int axis = 0;        // kRotateOp: 0 camera forward (roll), 1 camera right (tilt), 2 world up (spin)
  float amount = 0;    // kRotateOp: degrees; kDistanceOp: metres (positive = farther)
};
const ActionEffect& EffectOf(int action);
const char* ActionName(int action);

// An axis-aligned rectangle on the floor plan.
struct Rect {
  float x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool Overlaps(const Rect& o, float gap = 0) const {
    return x0 < o.x1 + gap && o.x0 < x1 + gap && y0 < o.y1 + gap && o.y0 < y1 + gap;
  }
};

struct Agent {
  float x = 0, y = 0;
  float yaw = 0;    // radians, 0 = +x, counter-clockwise
  float pitch = 0;  // radians, positive looks up
};

struct LayoutOptions {
  int pillows = 6;
  int shelves = 3;
  bool recoloured = false;  // every surface in one of two colours (paper B.3, recoloured room)
};

// Where a pillow started: on the floor, or on a surface (bookshelf board, table, wall shelf).
enum class Support { kFloor, kBookshelf, kTable, kShelf };

class World {
 public:
  World();
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // A new room (layout, colours, pillows, agent start), deterministic in the rng's state.
  void Reset(Rng& rng, const LayoutOptions& options);
  // One agent step: the action, then 1/15 s of physics in kSubstepsPerAction fixed steps.
  void Act(int action);

  // The boxes to draw (static room first, then the pillows in index order) and the camera.
  const Scene& scene() const { return scene_; }
  const Agent& agent() const { return agent_; }
  std::array<float, 3> Eye() const { return {agent_.x, agent_.y, kEyeHeight}; }
  std::array<float, 3> ViewDirection() const;

  int num_pillows() const { return static_cast<int>(pillows_.size()); }
  const Box& PillowBox(int i) const { return scene_.boxes[first_pillow_box_ + i]; }
  Support PillowSupport(int i) const { return pillows_[i].support; }
  int held() const { return held_; }  // pillow index, -1 when nothing is held
  float hold_distance() const { return hold_distance_; }
  // True when the last step had to move the held object off the view ray to keep it in the
  // room.
  bool held_clamped() const { return held_clamped_; }

  // The pillow the centre of view hits within `reach` of the eye (nothing in front of it), or -1.
  int CentrePillow(float reach = kGrabReach) const;
  // The pillow whose box a ray from `from` to `to` hits first, -1 for anything else or nothing.
  int FirstPillowOnRay(const std::array<float, 3>& from, const std::array<float, 3>& to) const;
  // True when the held object is inside furniture or a wall (release is refused then).
  bool HeldPenetratesStatic() const;

  // Floor-plan footprints of the furniture (walls excluded), for planning.
  const std::vector<Rect>& furniture_footprints() const { return footprints_; }
  // Is (x, y) inside the L with `margin` to every wall?
  static bool InRoom(float x, float y, float margin = 0);
  // The number of static boxes (walls, floor, ceiling, furniture) at the head of scene().boxes.
  int num_static_boxes() const { return first_pillow_box_; }

 private:
  struct Pillow {
    btRigidBody* body = nullptr;
    std::array<float, 3> half{};
    Support support = Support::kFloor;
  };
  struct Surface {  // a place a pillow may start on
    Support kind;
    float cx, cy, top;  // centre of its usable area, top height
    float along_x;      // 1: its long side runs along x, 0: along y
    float half_along, half_across;
  };

  void Clear();
  void AddStaticBox(const Box& box);
  void PlaceFurniture(Rng& rng, const LayoutOptions& options, std::vector<Surface>& surfaces,
                      const std::array<float, 3>& furniture_colour_a, const std::array<float, 3>& furniture_colour_b);
  void AddPillow(const std::array<float, 3>& center, const std::array<float, 3>& half, float yaw,
                 const std::array<float, 3>& rgb, Support support);
  void MoveAgent(float forward, float left);
  void UpdateHeld();
  void Grab();
  void Release();
  void RotateHeld(int axis, float degrees);
  void SyncScene();

  // Bullet, in creation order (destroyed in reverse).
  std::unique_ptr<btDefaultCollisionConfiguration> config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btSequentialImpulseConstraintSolver> solver_;
  std::unique_ptr<btDiscreteDynamicsWorld> world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMotionState>> motion_states_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;
  std::unique_ptr<btConvexShape> agent_shape_;

  Scene scene_;
  int first_pillow_box_ = 0;
  std::vector<Pillow> pillows_;
  std::vector<Rect> footprints_;
  Agent agent_;
  int held_ = -1;
  float hold_distance_ = 1.0f;
  bool held_clamped_ = false;
};

}  // namespace ssc::env::room3d
