#include "env/room3d/room3d_world.h"

#include <btBulletCollisionCommon.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

#include "common/base/check.h"

namespace ssc::env::room3d {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kDeg = kPi / 180.0f;
constexpr double kPhysicsStep = 1.0 / (kActionsPerSecond * kSubstepsPerAction);
constexpr float kWallThickness = 0.5f;  // thick enough that nothing tunnels through at 60 Hz
constexpr float kSlow = 0.025f, kMedium = 0.1f, kFast = 0.2f;  // metres per step: 0.375, 1.5, 3 m/s
constexpr float kPillowMass = 0.5f;
// The agent's capsule spans z in [0.05, 1.45]: it clears the floor (so a sweep never hits it)
// and meets everything a person would, table tops and shelves included.
constexpr float kAgentBottom = 0.05f, kAgentTop = 1.45f;

using A = ActionEffect;
constexpr ActionEffect Move(float f, float l, float turn = 0) { return {f, l, turn, 0, A::kNone, 0, 0}; }
constexpr ActionEffect Turn(float t) { return {0, 0, t, 0, A::kNone, 0, 0}; }
constexpr ActionEffect Look(float l) { return {0, 0, 0, l, A::kNone, 0, 0}; }
constexpr ActionEffect Rot(int axis, float deg) { return {0, 0, 0, 0, A::kRotateOp, axis, deg}; }
constexpr ActionEffect Dist(float m) { return {0, 0, 0, 0, A::kDistanceOp, 0, m}; }
constexpr ActionEffect Op(ActionEffect::Op op) { return {0, 0, 0, 0, op, 0, 0}; }

constexpr ActionEffect kEffects[kNumActions] = {
    {},
    Move(kSlow, 0), Move(kMedium, 0), Move(kFast, 0), Move(-kSlow, 0), Move(-kMedium, 0), Move(-kFast, 0),
    Move(0, kSlow), Move(0, kMedium), Move(0, kFast), Move(0, -kSlow), Move(0, -kMedium), Move(0, -kFast),
    Turn(2), Turn(6), Turn(15), Turn(-2), Turn(-6), Turn(-15),
    Look(2), Look(6), Look(-2), Look(-6),
    Move(kMedium, 0, 6), Move(kMedium, 0, -6), Move(kMedium, 0, 15), Move(kMedium, 0, -15),
    Move(-kMedium, 0, 6), Move(-kMedium, 0, -6), Move(-kMedium, 0, 15), Move(-kMedium, 0, -15),
    Op(A::kGrabOp), Op(A::kReleaseOp),
    Rot(0, 15), Rot(0, -15), Rot(1, 15), Rot(1, -15), Rot(2, 15), Rot(2, -15),
    Dist(-0.05f), Dist(0.05f),
    Rot(2, 45), Rot(2, -45), Rot(1, 45), Rot(1, -45)};

constexpr const char* kNames[kNumActions] = {
    "noop", "forward_slow", "forward", "forward_fast", "back_slow", "back", "back_fast",
    "left_slow", "left", "left_fast", "right_slow", "right", "right_fast",
    "turn_left_small", "turn_left", "turn_left_large", "turn_right_small", "turn_right", "turn_right_large",
    "look_up_small", "look_up", "look_down_small", "look_down",
    "forward_turn_left", "forward_turn_right", "forward_turn_left_large", "forward_turn_right_large",
    "back_turn_left", "back_turn_right", "back_turn_left_large", "back_turn_right_large",
    "grab", "release",
    "roll_held_left", "roll_held_right", "tilt_held_up", "tilt_held_down", "spin_held_left", "spin_held_right",
    "held_closer", "held_farther",
    "spin_held_left_large", "spin_held_right_large", "tilt_held_up_large", "tilt_held_down_large"};

btVector3 V(const std::array<float, 3>& a) { return btVector3(a[0], a[1], a[2]); }

std::array<float, 3> RandomColour(Rng& rng) { return {rng.UniformF(), rng.UniformF(), rng.UniformF()}; }

// The AABB half extents of a box with half extents `half` under rotation `q`.
btVector3 AabbHalf(const btQuaternion& q, const std::array<float, 3>& half) {
  const btMatrix3x3 m(q);
  btVector3 e;
  for (int r = 0; r < 3; ++r)
    e[r] = std::abs(m[r][0]) * half[0] + std::abs(m[r][1]) * half[1] + std::abs(m[r][2]) * half[2];
  return e;
}

// Clamps (x, y) so that a rectangle of half extents (ex, ey) centred there lies in the L: the
// L is the union of the arms [0, 6] x [0, 3] and [0, 3] x [0, 6], and its erosion by a box is
// the union of the arms' erosions.
bool ClampToRoom(float& x, float& y, float ex, float ey) {
  auto clamp_to = [&](float x_hi, float y_hi, float& cx, float& cy) {
    cx = std::clamp(x, ex, x_hi - ex);
    cy = std::clamp(y, ey, y_hi - ey);
    return (cx - x) * (cx - x) + (cy - y) * (cy - y);
  };
  float ax, ay, bx, by;
  const float da = clamp_to(kRoomSize, kRoomHalf, ax, ay);
  const float db = clamp_to(kRoomHalf, kRoomSize, bx, by);
  if (da == 0 || db == 0) return false;
  if (da <= db) x = ax, y = ay;
  else x = bx, y = by;
  return true;
}

// A convex sweep that skips the bodies in `ignore` (the held object; pillows the agent already
// overlaps, so a pillow released onto the agent never pins it).
struct SweepCallback : btCollisionWorld::ClosestConvexResultCallback {
  SweepCallback(const btVector3& from, const btVector3& to) : ClosestConvexResultCallback(from, to) {}
  bool needsCollision(btBroadphaseProxy* proxy) const override {
    const auto* obj = static_cast<const btCollisionObject*>(proxy->m_clientObject);
    for (const btCollisionObject* i : ignore)
      if (i == obj) return false;
    return ClosestConvexResultCallback::needsCollision(proxy);
  }
  std::vector<const btCollisionObject*> ignore;
};

struct OverlapCallback : btCollisionWorld::ContactResultCallback {
  btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper* a, int, int,
                           const btCollisionObjectWrapper* b, int, int) override {
    if (cp.getDistance() < max_distance) {
      hits.push_back(a->getCollisionObject());
      hits.push_back(b->getCollisionObject());
    }
    return 0;
  }
  btScalar max_distance = 0;
  std::vector<const btCollisionObject*> hits;
};

// One furniture piece: boxes in its own frame, `a` along the wall (centred), `b` out of the
// wall into the room (0 = the wall's face), z up.
struct LocalBox {
  float a, b, z, ha, hb, hz;
};

}  // namespace

const ActionEffect& EffectOf(int action) {
  SSC_CHECK_GE(action, 0);
  SSC_CHECK_LT(action, kNumActions);
  return kEffects[action];
}

const char* ActionName(int action) {
  SSC_CHECK_GE(action, 0);
  SSC_CHECK_LT(action, kNumActions);
  return kNames[action];
}

World::World() = default;
World::~World() { Clear(); }

void World::Clear() {
  if (world_) {
    for (auto& body : bodies_) world_->removeRigidBody(body.get());
  }
  bodies_.clear();
  motion_states_.clear();
  shapes_.clear();
  world_.reset();
  solver_.reset();
  broadphase_.reset();
  dispatcher_.reset();
  config_.reset();
  pillows_.clear();
  footprints_.clear();
  scene_.boxes.clear();
  held_ = -1;
  held_clamped_ = false;
}

bool World::InRoom(float x, float y, float margin) {
  const bool in_a = x >= margin && x <= kRoomSize - margin && y >= margin && y <= kRoomHalf - margin;
  const bool in_b = x >= margin && x <= kRoomHalf - margin && y >= margin && y <= kRoomSize - margin;
  return in_a || in_b;
}

std::array<float, 3> World::ViewDirection() const {
  const float c = std::cos(agent_.pitch);
  return {c * std::cos(agent_.yaw), c * std::sin(agent_.yaw), std::sin(agent_.pitch)};
}

void World::AddStaticBox(const Box& box) {
  auto shape = std::make_unique<btBoxShape>(V(box.half_extents));
  btTransform t;
  t.setIdentity();
  t.setOrigin(V(box.center));
  t.setRotation(btQuaternion(box.rotation[0], box.rotation[1], box.rotation[2], box.rotation[3]));
  btRigidBody::btRigidBodyConstructionInfo info(0, nullptr, shape.get());
  info.m_startWorldTransform = t;
  info.m_friction = 0.9;
  auto body = std::make_unique<btRigidBody>(info);
  body->setUserIndex(-1);
  world_->addRigidBody(body.get());
  shapes_.push_back(std::move(shape));
  bodies_.push_back(std::move(body));
  scene_.boxes.push_back(box);
}

void World::AddPillow(const std::array<float, 3>& center, const std::array<float, 3>& half, float yaw,
                      const std::array<float, 3>& rgb, Support support) {
  auto shape = std::make_unique<btBoxShape>(V(half));
  btVector3 inertia(0, 0, 0);
  shape->calculateLocalInertia(kPillowMass, inertia);
  btTransform t;
  t.setIdentity();
  t.setOrigin(V(center));
  t.setRotation(btQuaternion(btVector3(0, 0, 1), yaw));
  auto motion = std::make_unique<btDefaultMotionState>(t);
  btRigidBody::btRigidBodyConstructionInfo info(kPillowMass, motion.get(), shape.get(), inertia);
  info.m_friction = 0.9;
  info.m_restitution = 0;
  info.m_linearDamping = 0.2;
  auto body = std::make_unique<btRigidBody>(info);
  // Pillows slide but never tip or spin by themselves: their orientation changes only through
  // the rotate actions, so a pillow's top face stays what the agent last made it.
  body->setAngularFactor(btVector3(0, 0, 0));
  body->setCcdMotionThreshold(0.03);
  body->setCcdSweptSphereRadius(0.03);
  body->setUserIndex(static_cast<int>(pillows_.size()));
  world_->addRigidBody(body.get());
  pillows_.push_back({body.get(), half, support});
  Box box;
  box.center = center;
  box.half_extents = half;
  box.rgb = rgb;
  scene_.boxes.push_back(box);
  shapes_.push_back(std::move(shape));
  motion_states_.push_back(std::move(motion));
  bodies_.push_back(std::move(body));
}

void World::PlaceFurniture(Rng& rng, const LayoutOptions& options, std::vector<Surface>& surfaces,
                           const std::array<float, 3>& colour_a, const std::array<float, 3>& colour_b) {
  // The six inner wall segments of the L: start, direction along the wall, inward normal, length.
  struct Segment {
    float sx, sy, ux, uy, nx, ny, length;
  };
  static constexpr Segment kSegments[] = {
      {0, 0, 1, 0, 0, 1, kRoomSize},                    // south
      {kRoomSize, 0, 0, 1, -1, 0, kRoomHalf},           // east of the lower arm
      {kRoomSize, kRoomHalf, -1, 0, 0, -1, kRoomHalf},  // north of the lower arm
      {kRoomHalf, kRoomHalf, 0, 1, -1, 0, kRoomHalf},   // east of the upper arm
      {kRoomHalf, kRoomSize, -1, 0, 0, -1, kRoomHalf},  // north
      {0, kRoomSize, 0, -1, 1, 0, kRoomSize}};          // west
  struct Piece {
    Support kind;
    float width, depth;
    std::vector<LocalBox> boxes;
  };
  std::vector<Piece> pieces;
  // Bookshelf 1.0 x 0.35 x 1.8: back, two sides, four boards (pillows may sit on the middle two).
  pieces.push_back({Support::kBookshelf, 1.0f, 0.35f,
                    {{0, 0.01f, 0.9f, 0.5f, 0.01f, 0.9f}, {-0.49f, 0.175f, 0.9f, 0.01f, 0.175f, 0.9f},
                     {0.49f, 0.175f, 0.9f, 0.01f, 0.175f, 0.9f}, {0, 0.185f, 0.015f, 0.48f, 0.165f, 0.015f},
                     {0, 0.185f, 0.6f, 0.48f, 0.165f, 0.015f}, {0, 0.185f, 1.2f, 0.48f, 0.165f, 0.015f},
                     {0, 0.185f, 1.785f, 0.48f, 0.165f, 0.015f}}});
  // Chair 0.5 x 0.5: seat at 0.45 m, four legs, a back against the wall.
  pieces.push_back({Support::kFloor, 0.5f, 0.5f,
                    {{0, 0.27f, 0.45f, 0.22f, 0.22f, 0.025f}, {-0.2f, 0.07f, 0.21f, 0.02f, 0.02f, 0.21f},
                     {0.2f, 0.07f, 0.21f, 0.02f, 0.02f, 0.21f}, {-0.2f, 0.47f, 0.21f, 0.02f, 0.02f, 0.21f},
                     {0.2f, 0.47f, 0.21f, 0.02f, 0.02f, 0.21f}, {0, 0.06f, 0.77f, 0.22f, 0.02f, 0.3f}}});
  // Table 1.2 x 0.7, top at 0.76 m.
  pieces.push_back({Support::kTable, 1.2f, 0.7f,
                    {{0, 0.36f, 0.74f, 0.6f, 0.35f, 0.02f}, {-0.56f, 0.05f, 0.36f, 0.025f, 0.025f, 0.36f},
                     {0.56f, 0.05f, 0.36f, 0.025f, 0.025f, 0.36f}, {-0.56f, 0.67f, 0.36f, 0.025f, 0.025f, 0.36f},
                     {0.56f, 0.67f, 0.36f, 0.025f, 0.025f, 0.36f}}});
  // Wall-mounted shelves 0.8 x 0.3 at a random height in [0.9, 1.5] m.
  for (int s = 0; s < options.shelves; ++s) {
    const float z = static_cast<float>(rng.Uniform(0.9, 1.5));
    pieces.push_back({Support::kShelf, 0.8f, 0.3f, {{0, 0.15f, z, 0.4f, 0.15f, 0.015f}}});
  }
  float total = 0;
  for (const Segment& s : kSegments) total += s.length;
  for (const Piece& piece : pieces) {
    const std::array<float, 3> rgb = options.recoloured ? (rng.UniformInt(2) ? colour_a : colour_b) : RandomColour(rng);
    bool placed = false;
    for (int attempt = 0; attempt < 200 && !placed; ++attempt) {
      // A segment with probability proportional to its length, a position along it.
      float pick = static_cast<float>(rng.Uniform(0, total));
      const Segment* seg = &kSegments[0];
      for (const Segment& s : kSegments) {
        seg = &s;
        if (pick < s.length) break;
        pick -= s.length;
      }
      if (seg->length < piece.width + 0.1f) continue;
      const float t = static_cast<float>(rng.Uniform(piece.width / 2 + 0.05, seg->length - piece.width / 2 - 0.05));
      auto world_xy = [&](float a, float b) {
        return std::array<float, 2>{seg->sx + seg->ux * (t + a) + seg->nx * b, seg->sy + seg->uy * (t + a) + seg->ny * b};
      };
      const auto c0 = world_xy(-piece.width / 2, 0), c1 = world_xy(piece.width / 2, piece.depth);
      const Rect fp{std::min(c0[0], c1[0]), std::min(c0[1], c1[1]), std::max(c0[0], c1[0]), std::max(c0[1], c1[1])};
      // Clear of the other pieces by 0.6 m, so the agent can walk between them.
      bool free = InRoom((fp.x0 + fp.x1) / 2, (fp.y0 + fp.y1) / 2, 0.1f);
      for (const Rect& other : footprints_) free = free && !fp.Overlaps(other, 0.6f);
      // A footprint must not cross into the other arm beyond the room (its far corners inside).
      free = free && InRoom(fp.x0 + 0.01f, fp.y0 + 0.01f) && InRoom(fp.x1 - 0.01f, fp.y1 - 0.01f) &&
             InRoom(fp.x0 + 0.01f, fp.y1 - 0.01f) && InRoom(fp.x1 - 0.01f, fp.y0 + 0.01f);
      if (!free) continue;
      const bool along_x = seg->ux != 0;
      for (const LocalBox& lb : piece.boxes) {
        const auto xy = world_xy(lb.a, lb.b);
        Box box;
        box.center = {xy[0], xy[1], lb.z};
        box.half_extents = along_x ? std::array<float, 3>{lb.ha, lb.hb, lb.hz} : std::array<float, 3>{lb.hb, lb.ha, lb.hz};
        box.rgb = rgb;
        AddStaticBox(box);
      }
      footprints_.push_back(fp);
      const auto centre = world_xy(0, piece.depth / 2 + (piece.kind == Support::kBookshelf ? 0.01f : 0.0f));
      const float usable_along = piece.width / 2 - 0.04f;
      const float usable_across = piece.depth / 2 - 0.02f;
      if (piece.kind == Support::kBookshelf) {
        for (float board : {0.615f, 1.215f})
          surfaces.push_back({Support::kBookshelf, centre[0], centre[1], board, along_x ? 1.0f : 0.0f,
                              usable_along - 0.02f, usable_across - 0.02f});
      } else if (piece.kind == Support::kTable) {
        surfaces.push_back({Support::kTable, centre[0], centre[1], 0.76f, along_x ? 1.0f : 0.0f, usable_along,
                            usable_across});
      } else if (piece.kind == Support::kShelf) {
        surfaces.push_back({Support::kShelf, centre[0], centre[1], piece.boxes[0].z + 0.015f, along_x ? 1.0f : 0.0f,
                            usable_along, usable_across});
      }
      placed = true;
    }
    // A piece that finds no room after 200 tries is left out of this episode's room.
  }
}

void World::Reset(Rng& rng, const LayoutOptions& options) {
  Clear();
  config_ = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher_ = std::make_unique<btCollisionDispatcher>(config_.get());
  broadphase_ = std::make_unique<btDbvtBroadphase>();
  solver_ = std::make_unique<btSequentialImpulseConstraintSolver>();
  world_ = std::make_unique<btDiscreteDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(), config_.get());
  world_->setGravity(btVector3(0, 0, -9.81));
  if (!agent_shape_) {
    agent_shape_ = std::make_unique<btCapsuleShapeZ>(kAgentRadius, kAgentTop - kAgentBottom - 2 * kAgentRadius);
  }

  // Colours: each surface class its own random colour, or (recoloured) one of two.
  const std::array<float, 3> c1 = RandomColour(rng), c2 = RandomColour(rng);
  auto pick = [&]() { return options.recoloured ? (rng.UniformInt(2) ? c1 : c2) : RandomColour(rng); };
  const std::array<float, 3> wall_rgb = pick(), floor_rgb = pick(), ceiling_rgb = pick();

  // Floor and ceiling slabs over the bounding box, four outer walls, and the block filling the
  // cut quadrant (its two faces towards the room are the L's inner walls).
  const float s = kRoomSize, h = kRoomHalf, t = kWallThickness, c = s / 2;
  auto box = [](std::array<float, 3> center, std::array<float, 3> half, std::array<float, 3> rgb) {
    Box b;
    b.center = center;
    b.half_extents = half;
    b.rgb = rgb;
    return b;
  };
  AddStaticBox(box({c, c, -0.125f}, {c + t, c + t, 0.125f}, floor_rgb));
  AddStaticBox(box({c, c, kWallHeight + 0.125f}, {c + t, c + t, 0.125f}, ceiling_rgb));
  const float zc = kWallHeight / 2, hz = kWallHeight / 2;
  AddStaticBox(box({c, -t / 2, zc}, {c + t, t / 2, hz}, wall_rgb));               // south
  AddStaticBox(box({-t / 2, c, zc}, {t / 2, c + t, hz}, wall_rgb));               // west
  AddStaticBox(box({s + t / 2, h / 2, zc}, {t / 2, h / 2 + t, hz}, wall_rgb));    // east of the lower arm
  AddStaticBox(box({h / 2, s + t / 2, zc}, {h / 2 + t, t / 2, hz}, wall_rgb));    // north of the upper arm
  AddStaticBox(box({(h + s + t) / 2, (h + s + t) / 2, zc}, {(s + t - h) / 2, (s + t - h) / 2, hz}, wall_rgb));

  std::vector<Surface> surfaces;
  PlaceFurniture(rng, options, surfaces, c1, c2);
  first_pillow_box_ = static_cast<int>(scene_.boxes.size());

  // The agent: a free spot clear of furniture, a random heading, level gaze.
  for (int attempt = 0;; ++attempt) {
    SSC_CHECK_LT(attempt, 10000);
    const float x = static_cast<float>(rng.Uniform(0.4, s - 0.4)), y = static_cast<float>(rng.Uniform(0.4, s - 0.4));
    if (!InRoom(x, y, 0.4f)) continue;
    const Rect me{x - 0.4f, y - 0.4f, x + 0.4f, y + 0.4f};
    bool free = true;
    for (const Rect& fp : footprints_) free = free && !me.Overlaps(fp);
    if (!free) continue;
    agent_ = {x, y, static_cast<float>(rng.Uniform(-kPi, kPi)), 0.0f};
    break;
  }

  // Pillows: about a third on a free surface (each holds one), the rest on the floor.
  std::vector<bool> surface_used(surfaces.size(), false);
  std::vector<Rect> floor_rects;
  for (int i = 0; i < options.pillows; ++i) {
    // Long and wide enough that a pillow's top fills an 8x8 patch from where the experts look.
    const std::array<float, 3> half = {static_cast<float>(rng.Uniform(0.16, 0.22)),
                                       static_cast<float>(rng.Uniform(0.12, 0.15)),
                                       static_cast<float>(rng.Uniform(0.05, 0.07))};
    const std::array<float, 3> rgb = pick();
    const bool on_surface = rng.UniformInt(3) == 0;
    std::vector<int> free_surfaces;
    for (size_t k = 0; k < surfaces.size(); ++k)
      if (!surface_used[k]) free_surfaces.push_back(static_cast<int>(k));
    if (on_surface && !free_surfaces.empty()) {
      const int k = free_surfaces[rng.UniformInt(free_surfaces.size())];
      surface_used[k] = true;
      const Surface& sf = surfaces[k];
      const float slack = std::max(0.0f, sf.half_along - half[0]);
      const float off = static_cast<float>(rng.Uniform(-slack, slack));
      const float x = sf.cx + (sf.along_x > 0 ? off : 0), y = sf.cy + (sf.along_x > 0 ? 0 : off);
      AddPillow({x, y, sf.top + half[2] + 0.002f}, half, sf.along_x > 0 ? 0.0f : kPi / 2, rgb, sf.kind);
      continue;
    }
    for (int attempt = 0;; ++attempt) {
      SSC_CHECK_LT(attempt, 10000);
      const float x = static_cast<float>(rng.Uniform(0.3, s - 0.3)), y = static_cast<float>(rng.Uniform(0.3, s - 0.3));
      const bool turned = rng.UniformInt(2) == 1;
      const float ex = turned ? half[1] : half[0], ey = turned ? half[0] : half[1];
      if (!InRoom(x, y, std::max(ex, ey) + 0.1f)) continue;
      const Rect r{x - ex, y - ey, x + ex, y + ey};
      bool free = std::hypot(x - agent_.x, y - agent_.y) > 0.6f;
      for (const Rect& fp : footprints_) free = free && !r.Overlaps(fp, 0.1f);
      for (const Rect& o : floor_rects) free = free && !r.Overlaps(o, 0.1f);
      if (!free) continue;
      floor_rects.push_back(r);
      AddPillow({x, y, half[2] + 0.002f}, half, turned ? kPi / 2 : 0.0f, rgb, Support::kFloor);
      break;
    }
  }
  hold_distance_ = 1.0f;
  // Half a second of physics so the pillows rest (they start 2 mm above their support) before
  // the first frame.
  for (int i = 0; i < 30; ++i) world_->stepSimulation(kPhysicsStep, 0);
  SyncScene();
}

void World::MoveAgent(float forward, float left) {
  const float c = std::cos(agent_.yaw), sn = std::sin(agent_.yaw);
  const float dx = forward * c - left * sn, dy = forward * sn + left * c;
  const float zc = (kAgentBottom + kAgentTop) / 2;
  btTransform from;
  from.setIdentity();
  from.setOrigin(btVector3(agent_.x, agent_.y, zc));
  // Pillows the agent stands in (one released onto it) do not block it.
  std::vector<const btCollisionObject*> ignore;
  if (held_ >= 0) ignore.push_back(pillows_[held_].body);
  {
    btCollisionObject probe;
    probe.setCollisionShape(agent_shape_.get());
    probe.setWorldTransform(from);
    OverlapCallback overlap;
    overlap.max_distance = -0.001;
    world_->contactTest(&probe, overlap);
    for (const btCollisionObject* o : overlap.hits)
      if (o != &probe && o->getUserIndex() >= 0) ignore.push_back(o);
  }
  // The full move, else a slide along x or y (walls and furniture are axis-aligned), else as far
  // as the full move goes short of the obstacle.
  const std::array<std::array<float, 2>, 3> candidates = {{{dx, dy}, {dx, 0}, {0, dy}}};
  float best_fraction = 0;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const float mx = candidates[k][0], my = candidates[k][1];
    const float len = std::hypot(mx, my);
    if (len < 1e-6f) continue;
    btTransform to = from;
    to.setOrigin(btVector3(agent_.x + mx, agent_.y + my, zc));
    SweepCallback cb(from.getOrigin(), to.getOrigin());
    cb.ignore = ignore;
    world_->convexSweepTest(agent_shape_.get(), from, to, cb);
    if (!cb.hasHit()) {
      agent_.x += mx;
      agent_.y += my;
      return;
    }
    if (k == 0) best_fraction = std::max(0.0f, static_cast<float>(cb.m_closestHitFraction) - 0.01f / len);
  }
  agent_.x += best_fraction * dx;
  agent_.y += best_fraction * dy;
}

void World::UpdateHeld() {
  if (held_ < 0) return;
  btRigidBody* body = pillows_[held_].body;
  btTransform t = body->getWorldTransform();
  const auto eye = Eye();
  const auto dir = ViewDirection();
  float x = eye[0] + hold_distance_ * dir[0], y = eye[1] + hold_distance_ * dir[1];
  float z = eye[2] + hold_distance_ * dir[2];
  const btVector3 e = AabbHalf(t.getRotation(), pillows_[held_].half);
  held_clamped_ = ClampToRoom(x, y, static_cast<float>(e.x()) + 0.01f, static_cast<float>(e.y()) + 0.01f);
  const float z_lo = static_cast<float>(e.z()) + 0.005f, z_hi = kWallHeight - static_cast<float>(e.z()) - 0.005f;
  if (z < z_lo || z > z_hi) held_clamped_ = true;
  z = std::clamp(z, z_lo, z_hi);
  t.setOrigin(btVector3(x, y, z));
  body->setWorldTransform(t);
  body->getMotionState()->setWorldTransform(t);
}

int World::FirstPillowOnRay(const std::array<float, 3>& from, const std::array<float, 3>& to) const {
  btCollisionWorld::ClosestRayResultCallback cb(V(from), V(to));
  world_->rayTest(V(from), V(to), cb);
  if (!cb.hasHit()) return -1;
  return cb.m_collisionObject->getUserIndex();
}

int World::CentrePillow(float reach) const {
  const auto eye = Eye(), dir = ViewDirection();
  return FirstPillowOnRay(eye, {eye[0] + reach * dir[0], eye[1] + reach * dir[1], eye[2] + reach * dir[2]});
}

bool World::HeldPenetratesStatic() const {
  if (held_ < 0) return false;
  OverlapCallback overlap;
  overlap.max_distance = -0.005;
  world_->contactTest(pillows_[held_].body, overlap);
  for (const btCollisionObject* o : overlap.hits)
    if (o != pillows_[held_].body && o->getUserIndex() < 0) return true;
  return false;
}

void World::Grab() {
  if (held_ >= 0) return;
  const int hit = CentrePillow();
  if (hit < 0) return;
  btRigidBody* body = pillows_[hit].body;
  const auto eye = Eye();
  const btVector3 p = body->getWorldTransform().getOrigin();
  hold_distance_ = std::clamp(static_cast<float>((p - V(eye)).length()), kMinHold, kMaxHold);
  body->setCollisionFlags(body->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  body->setActivationState(DISABLE_DEACTIVATION);
  body->setLinearVelocity(btVector3(0, 0, 0));
  held_ = hit;
}

void World::Release() {
  if (held_ < 0 || HeldPenetratesStatic()) return;
  btRigidBody* body = pillows_[held_].body;
  body->setCollisionFlags(body->getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
  body->forceActivationState(ACTIVE_TAG);
  body->setLinearVelocity(btVector3(0, 0, 0));
  body->setAngularVelocity(btVector3(0, 0, 0));
  held_ = -1;
  held_clamped_ = false;
}

void World::RotateHeld(int axis, float degrees) {
  if (held_ < 0) return;
  btRigidBody* body = pillows_[held_].body;
  btVector3 a;
  const float c = std::cos(agent_.yaw), sn = std::sin(agent_.yaw);
  if (axis == 0) a = btVector3(c, sn, 0);        // the camera's forward (level): roll
  else if (axis == 1) a = btVector3(sn, -c, 0);  // the camera's right: tilt
  else a = btVector3(0, 0, 1);                   // world up: spin
  btTransform t = body->getWorldTransform();
  t.setRotation((btQuaternion(a, degrees * kDeg) * t.getRotation()).normalized());
  body->setWorldTransform(t);
  body->getMotionState()->setWorldTransform(t);
}

void World::Act(int action) {
  const ActionEffect& e = EffectOf(action);
  if (e.turn != 0) {
    agent_.yaw += e.turn * kDeg;
    if (agent_.yaw > kPi) agent_.yaw -= 2 * kPi;
    if (agent_.yaw < -kPi) agent_.yaw += 2 * kPi;
  }
  if (e.look != 0) {
    agent_.pitch = std::clamp(agent_.pitch + e.look * kDeg, -kMaxPitchDegrees * kDeg, kMaxPitchDegrees * kDeg);
  }
  if (e.forward != 0 || e.left != 0) MoveAgent(e.forward, e.left);
  switch (e.op) {
    case ActionEffect::kGrabOp: Grab(); break;
    case ActionEffect::kReleaseOp: Release(); break;
    case ActionEffect::kRotateOp: RotateHeld(e.axis, e.amount); break;
    case ActionEffect::kDistanceOp:
      if (held_ >= 0) hold_distance_ = std::clamp(hold_distance_ + e.amount, kMinHold, kMaxHold);
      break;
    case ActionEffect::kNone: break;
  }
  UpdateHeld();
  if (held_ >= 0) {
    // A kinematic body does not wake sleeping ones it pushes.
    for (const Pillow& p : pillows_) p.body->activate();
  }
  for (int i = 0; i < kSubstepsPerAction; ++i) world_->stepSimulation(kPhysicsStep, 0);
  SyncScene();
}

void World::SyncScene() {
  for (size_t i = 0; i < pillows_.size(); ++i) {
    const btTransform& t = pillows_[i].body->getWorldTransform();
    Box& box = scene_.boxes[first_pillow_box_ + i];
    const btVector3& o = t.getOrigin();
    const btQuaternion q = t.getRotation();
    box.center = {static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z())};
    box.rotation = {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()),
                    static_cast<float>(q.w())};
  }
  scene_.camera.position = Eye();
  scene_.camera.yaw = agent_.yaw;
  scene_.camera.pitch = agent_.pitch;
  scene_.camera.vertical_fov_degrees = kVerticalFovDegrees;
}

}  // namespace ssc::env::room3d
