// The 3D room: Bullet's precision, the layout, the actions (grab, carry, release, rotate), the
// tasks and their goal distributions, the experts, determinism of the rendered frames.
#include "env/room3d/room3d.h"

#include <btBulletDynamicsCommon.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "env/experts.h"

namespace ssc::env {
namespace {

using room3d::World;

// The room links Bullet's double-precision build; compiled without BT_USE_DOUBLE_PRECISION
// these headers would describe single-precision structs to it.
static_assert(sizeof(btScalar) == sizeof(double), "BT_USE_DOUBLE_PRECISION must match Debian's Bullet build");

TEST(Room3dBulletTest, HeadersAndLibraryAgreeOnPrecision) {
  // A ball dropped for 1 s falls g/2 metres: with mismatched headers the library reads the
  // structs at the wrong offsets and this comes out as garbage (or crashes).
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher(&config);
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world(&dispatcher, &broadphase, &solver, &config);
  world.setGravity(btVector3(0, 0, -9.81));
  btSphereShape shape(0.1);
  btVector3 inertia;
  shape.calculateLocalInertia(1.0, inertia);
  btRigidBody::btRigidBodyConstructionInfo info(1.0, nullptr, &shape, inertia);
  info.m_startWorldTransform.setIdentity();
  info.m_startWorldTransform.setOrigin(btVector3(1, 2, 10));
  btRigidBody body(info);
  body.setDamping(0, 0);
  world.addRigidBody(&body);
  for (int i = 0; i < 60; ++i) world.stepSimulation(1.0 / 60, 0);
  const btVector3 p = body.getWorldTransform().getOrigin();
  EXPECT_NEAR(p.x(), 1.0, 1e-9);
  EXPECT_NEAR(p.y(), 2.0, 1e-9);
  EXPECT_NEAR(p.z(), 10.0 - 9.81 / 2, 0.1);  // semi-implicit Euler overshoots by g dt / 2
  world.removeRigidBody(&body);
}

std::unique_ptr<Room3dEnv> MakeRoom(const std::map<std::string, std::string>& params = {}) {
  auto env = MakeEnv("room3d", params);
  EXPECT_TRUE(env.ok()) << env.status().message();
  if (!env.ok()) return nullptr;
  return std::unique_ptr<Room3dEnv>(static_cast<Room3dEnv*>(std::move(env).value().release()));
}

// Distance from (x, y) to the nearest wall: the bounding square's sides and the cut quadrant
// (whose corner is round for a body that slides around it).
float WallClearance(float x, float y) {
  const float to_box = std::min({x, y, room3d::kRoomSize - x, room3d::kRoomSize - y});
  const float dx = std::max(room3d::kRoomHalf - x, 0.0f), dy = std::max(room3d::kRoomHalf - y, 0.0f);
  return std::min(to_box, std::hypot(dx, dy));
}

void ExpectInsideRoom(const World& w, const std::string& where) {
  for (int i = 0; i < w.num_pillows(); ++i) {
    const auto& b = w.PillowBox(i);
    EXPECT_TRUE(World::InRoom(b.center[0], b.center[1])) << where << " pillow " << i << " at " << b.center[0] << ","
                                                        << b.center[1];
    EXPECT_GT(b.center[2], 0.0f) << where << " pillow " << i;
    EXPECT_LT(b.center[2], room3d::kWallHeight) << where << " pillow " << i;
  }
  EXPECT_GE(WallClearance(w.agent().x, w.agent().y), room3d::kAgentRadius - 0.005f)
      << where << " agent at " << w.agent().x << "," << w.agent().y;
}

TEST(Room3dTest, SpecShapesAndTasks) {
  auto env = MakeRoom();
  ASSERT_TRUE(env);
  EXPECT_EQ(env->spec().height, 72);
  EXPECT_EQ(env->spec().width, 96);
  EXPECT_EQ(env->spec().channels, 3);
  EXPECT_EQ(env->spec().num_actions, 45);
  EXPECT_EQ(env->spec().max_steps, 500);
  EXPECT_EQ(env->spec().goal.dim, 3);
  EXPECT_EQ(MakeRoom({{"task", "colour_pair"}})->spec().goal.dim, 6);
  EXPECT_EQ(MakeRoom({{"task", "recoloured"}})->spec().goal.dim, 3);
  EXPECT_EQ(MakeRoom({{"task", "recoloured_pair"}})->spec().goal.dim, 6);
  auto loc = MakeRoom({{"task", "location"}});
  EXPECT_EQ(loc->spec().goal.dim, 2);
  EXPECT_EQ(loc->spec().goal.high[0], 6.0f);
  auto small = MakeRoom({{"height", "24"}, {"width", "32"}});
  EXPECT_EQ(small->spec().obs_size(), 24 * 32 * 3);
  // The patch keeps its share of the view: 8x8 at 72x96, 3x3 at 24x32.
  EXPECT_EQ(env->patches().rows, 8);
  EXPECT_EQ(env->patches().cols, 8);
  EXPECT_EQ(env->patches().row0, 32);
  EXPECT_EQ(env->patches().centre_col0, 44);
  EXPECT_EQ(env->patches().left_col0, 36);
  EXPECT_EQ(env->patches().right_col0, 52);
  EXPECT_EQ(small->patches().rows, 3);
  EXPECT_EQ(small->patches().cols, 3);
  for (int a = 0; a < room3d::kNumActions; ++a) EXPECT_NE(std::string(room3d::ActionName(a)), "");
}

TEST(Room3dTest, BadParamsNameTheParam) {
  struct Case {
    std::string key, value;
  };
  for (const Case& c : std::vector<Case>{{"task", "dance"}, {"height", "0"}, {"width", "0"}, {"pillows", "-1"},
                                         {"shelves", "-2"}, {"max_steps", "0"}, {"epsilon", "-1"},
                                         {"oracle_views", "1.5"}}) {
    auto env = MakeEnv("room3d", {{c.key, c.value}});
    ASSERT_FALSE(env.ok()) << c.key;
    EXPECT_NE(env.status().message().find("'" + c.key + "'"), std::string::npos) << env.status().message();
    EXPECT_NE(env.status().message().find(c.value), std::string::npos) << env.status().message();
    auto spec = SpecOf("room3d", {{c.key, c.value}});
    ASSERT_FALSE(spec.ok());
    EXPECT_EQ(spec.status().message(), env.status().message());
  }
  auto env = MakeEnv("room3d", {{"task", "dance"}});
  EXPECT_NE(env.status().message().find("colour_pair"), std::string::npos) << "lists the tasks";
}

TEST(Room3dTest, LayoutHasFurnitureAndPillowsInsideTheRoom) {
  auto env = MakeRoom();
  int on_surfaces = 0, on_floor = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    env->Reset(seed);
    const World& w = env->world();
    EXPECT_EQ(w.num_pillows(), 6);
    // Bookshelf, chair, table and 3 shelves: at least 4 pieces fit in every room.
    EXPECT_GE(w.furniture_footprints().size(), 4u) << "seed " << seed;
    for (const auto& fp : w.furniture_footprints()) {
      EXPECT_TRUE(World::InRoom(fp.x0 + 0.005f, fp.y0 + 0.005f) && World::InRoom(fp.x1 - 0.005f, fp.y1 - 0.005f));
    }
    for (int i = 0; i < w.num_pillows(); ++i) (w.PillowSupport(i) == room3d::Support::kFloor ? on_floor : on_surfaces)++;
    ExpectInsideRoom(w, "seed " + std::to_string(seed));
  }
  EXPECT_GT(on_surfaces, 20);
  EXPECT_GT(on_floor, 60);
}

// Same seed and actions: the same world and the same pixels; another seed: another room.
TEST(Room3dTest, DeterministicUnderSeedIncludingPixels) {
  auto a = MakeRoom(), b = MakeRoom();
  std::vector<uint8_t> oa(a->spec().obs_size()), ob(oa.size());
  std::vector<float> goal(3, 0.5f);
  Rng actions(5);
  a->Reset(11);
  b->Reset(11);
  a->SetGoal(goal);
  b->SetGoal(goal);
  for (int i = 0; i < 300 && !a->episode_done(); ++i) {
    const int act = static_cast<int>(actions.UniformInt(room3d::kNumActions));
    a->Step(act);
    b->Step(act);
    a->Observe(oa);
    b->Observe(ob);
    ASSERT_EQ(oa, ob) << "step " << i;
    ASSERT_EQ(a->world().agent().x, b->world().agent().x);
    for (int p = 0; p < a->world().num_pillows(); ++p)
      ASSERT_EQ(a->world().PillowBox(p).center, b->world().PillowBox(p).center) << "step " << i;
  }
  a->Reset(11);
  b->Reset(12);
  a->Observe(oa);
  b->Observe(ob);
  EXPECT_NE(oa, ob);
  // Resetting to the same seed after an episode gives the first frame again.
  std::vector<uint8_t> first(oa.size());
  a->FirstObservation(first);
  a->Reset(11);
  a->Observe(oa);
  EXPECT_EQ(oa, first);
}

// The "10,000 random steps without a crash, no object leaving the room", every task.
TEST(Room3dTest, TenThousandRandomStepsKeepEverythingInTheRoom) {
  for (const char* task : {"colour", "colour_pair", "recoloured", "location"}) {
    auto env = MakeRoom({{"task", task}, {"height", "24"}, {"width", "32"}});
    Rng rng(3), goals(4);
    std::vector<float> goal(env->spec().goal.dim), achieved(goal.size());
    uint64_t seed = 100;
    env->Reset(seed++);
    env->SampleEvalGoal(goals, goal);
    env->SetGoal(goal);
    const int steps = std::string(task) == "colour" ? 10000 : 2500;
    int holds = 0;
    for (int i = 0; i < steps; ++i) {
      // Grab more often than uniform so carrying and rotating get exercised.
      int act = static_cast<int>(rng.UniformInt(room3d::kNumActions));
      if (rng.UniformInt(8) == 0) act = room3d::kGrab;
      const StepResult r = env->Step(act);
      holds += env->world().held() >= 0;
      ASSERT_TRUE(env->AchievedGoal(achieved));
      if (r.reward > 0) {
        ASSERT_TRUE(env->GoalMatches(achieved, goal));
      }
      if (i % 50 == 0) ExpectInsideRoom(env->world(), std::string(task) + " step " + std::to_string(i));
      if (r.done) {
        ExpectInsideRoom(env->world(), std::string(task) + " end of episode");
        env->Reset(seed++);
        env->SampleEvalGoal(goals, goal);
        env->SetGoal(goal);
      }
    }
    EXPECT_GT(holds, steps / 40) << task << ": random play should hold objects at times";
  }
}

// Runs the registered expert on oracle goals; returns the successes out of `episodes`.
int ExpertSuccesses(Room3dEnv& env, int episodes, uint64_t seed0, std::vector<int>* steps = nullptr) {
  std::vector<float> goal(env.spec().goal.dim);
  Rng rng(seed0 + 1000);
  int ok = 0;
  for (int e = 0; e < episodes; ++e) {
    env.Reset(seed0 + e);
    EXPECT_TRUE(env.SampleValidGoal(rng, goal));
    env.SetGoal(goal);
    while (!env.episode_done()) {
      auto a = ExpertAction(env);
      if (!a.ok()) {
        ADD_FAILURE() << "seed " << seed0 + e << ": " << a.status().message();
        break;
      }
      env.Step(*a);
    }
    ok += env.success();
    if (steps) steps->push_back(env.success() ? env.steps() : -1);
  }
  return ok;
}

TEST(Room3dExpertTest, TurnsTowardAPillowAndShowsItsColour) {
  auto env = MakeRoom();
  std::vector<int> steps;
  const int ok = ExpertSuccesses(*env, 20, 0, &steps);
  std::string s;
  for (int n : steps) s += std::to_string(n) + " ";
  EXPECT_EQ(ok, 20) << s;
}

TEST(Room3dExpertTest, CarriesAPillowBesideAnotherAndShowsThePair) {
  auto env = MakeRoom({{"task", "colour_pair"}});
  std::vector<int> steps;
  const int ok = ExpertSuccesses(*env, 20, 0, &steps);
  std::string s;
  for (int n : steps) s += std::to_string(n) + " ";
  EXPECT_GE(ok, 18) << s;
}

TEST(Room3dExpertTest, ReachesLocations) {
  auto env = MakeRoom({{"task", "location"}});
  EXPECT_EQ(ExpertSuccesses(*env, 20, 0), 20);
}

// Grab, carry, rotate, closer/farther, release, driven by hand: the pillow follows the camera on
// the centre ray, turns with the rotate actions, and falls where it was let go.
TEST(Room3dTest, GrabCarryRotateRelease) {
  // A tolerance below the renderer's rounding (0.5/255 a channel): looking at the pillow before
  // the grab does not end the episode.
  auto env = MakeRoom({{"epsilon", "0.001"}});
  std::vector<float> goal(3, 0.5f);
  int released = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    env->Reset(seed);
    env->SetGoal(goal);
    const World& w = env->world();
    // The expert's fetch brings the agent to a pillow and grabs it (single-colour goal = its top).
    const auto top = env->PillowTopColour(env->ReachablePillows().front());
    env->Reset(seed);
    env->SetGoal(std::vector<float>(top.begin(), top.end()));
    int guard = 0;
    while (w.held() < 0 && !env->episode_done() && guard++ < 400) {
      auto a = ExpertAction(*env);
      ASSERT_TRUE(a.ok()) << a.status().message();
      env->Step(*a);
    }
    ASSERT_GE(w.held(), 0) << "seed " << seed;
    const int held = w.held();
    auto on_ray = [&] {
      const auto eye = w.Eye(), dir = w.ViewDirection();
      const auto& c = w.PillowBox(held).center;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], eye[k] + w.hold_distance() * dir[k], 1e-3) << "seed " << seed;
    };
    // Close, level gaze, away from walls: turn until the room does not clamp it.
    while (w.hold_distance() > room3d::kMinHold + 1e-3f && !env->episode_done()) env->Step(room3d::kHeldCloser);
    while (w.agent().pitch < -0.01f && !env->episode_done()) env->Step(room3d::kLookUpSmall);
    for (int i = 0; i < 24 && w.held_clamped() && !env->episode_done(); ++i) env->Step(room3d::kTurnLeftLarge);
    if (env->episode_done() || w.held_clamped()) continue;
    on_ray();
    // It follows the camera: a turn moves it along the circle of the hold distance.
    env->Step(room3d::kTurnLeft);
    if (!w.held_clamped()) on_ray();
    // Closer/farther change the hold distance by 5 cm within [0.5, 1.5] m.
    const float d0 = w.hold_distance();
    env->Step(room3d::kHeldFarther);
    EXPECT_NEAR(w.hold_distance(), std::min(d0 + 0.05f, room3d::kMaxHold), 1e-5);
    env->Step(room3d::kHeldCloser);
    env->Step(room3d::kHeldCloser);
    EXPECT_NEAR(w.hold_distance(), std::max(std::min(d0 + 0.05f, room3d::kMaxHold) - 0.1f, room3d::kMinHold), 1e-5);
    // Spin 45 degrees about the vertical: its +x face normal turns by 45 degrees in the plane.
    const auto n0 = room3d::FaceNormals(w.PillowBox(held))[0];
    env->Step(room3d::kSpinHeldLeftLarge);
    const auto n1 = room3d::FaceNormals(w.PillowBox(held))[0];
    EXPECT_NEAR(n0[0] * n1[0] + n0[1] * n1[1] + n0[2] * n1[2], std::cos(3.14159265f / 4), 1e-3);
    EXPECT_NEAR(n1[2], n0[2], 1e-4) << "a spin keeps the normal's height";
    // Tilting twice by 45 degrees turns the top face to a side.
    env->Step(room3d::kTiltHeldUpLarge);
    env->Step(room3d::kTiltHeldUpLarge);
    const auto n_up = room3d::FaceNormals(w.PillowBox(held))[4];
    EXPECT_LT(std::abs(n_up[2]), 0.05f) << "the old top now faces sideways";
    env->Step(room3d::kTiltHeldDownLarge);
    env->Step(room3d::kTiltHeldDownLarge);
    // Release: it falls straight down where it was (pillows do not tip) and rests.
    for (int i = 0; i < 24 && w.HeldPenetratesStatic() && !env->episode_done(); ++i) env->Step(room3d::kTurnLeftLarge);
    if (env->episode_done() || w.HeldPenetratesStatic()) continue;
    const auto at = w.PillowBox(held).center;
    env->Step(room3d::kRelease);
    EXPECT_EQ(w.held(), -1);
    for (int i = 0; i < 30 && !env->episode_done(); ++i) env->Step(room3d::kNoop);
    const auto& c = w.PillowBox(held).center;
    EXPECT_LT(c[2], at[2] + 1e-3) << "it fell";
    EXPECT_LT(std::hypot(c[0] - at[0], c[1] - at[1]), 0.3f) << "it fell where it was let go";
    ExpectInsideRoom(w, "after release");
    ++released;
  }
  EXPECT_GE(released, 6) << "most rooms run the whole sequence";
}

// Recoloured: every surface takes one of two colours, so the first frame shows at most two
// albedos (each shaded by its faces' normals).
TEST(Room3dTest, RecolouredRoomUsesTwoColours) {
  auto env = MakeRoom({{"task", "recoloured"}});
  for (uint64_t seed = 0; seed < 5; ++seed) {
    env->Reset(seed);
    const auto& boxes = env->world().scene().boxes;
    std::vector<std::array<float, 3>> albedos;
    for (const auto& b : boxes)
      if (std::find(albedos.begin(), albedos.end(), b.rgb) == albedos.end()) albedos.push_back(b.rgb);
    EXPECT_LE(albedos.size(), 2u) << "seed " << seed;
  }
  auto plain = MakeRoom();
  plain->Reset(0);
  std::vector<std::array<float, 3>> albedos;
  for (const auto& b : plain->world().scene().boxes)
    if (std::find(albedos.begin(), albedos.end(), b.rgb) == albedos.end()) albedos.push_back(b.rgb);
  EXPECT_GT(albedos.size(), 5u);
}

// Reward implies the achieved goal matches; the achieved colour is the rendered patch mean.
TEST(Room3dTest, AchievedColourIsThePatchMean) {
  auto env = MakeRoom({{"task", "colour_pair"}});
  env->Reset(3);
  std::vector<uint8_t> obs(env->spec().obs_size());
  std::vector<float> achieved(6);
  env->Observe(obs);
  ASSERT_TRUE(env->AchievedGoal(achieved));
  const auto& p = env->patches();
  for (int side = 0; side < 2; ++side) {
    const int col0 = side == 0 ? p.left_col0 : p.right_col0;
    for (int ch = 0; ch < 3; ++ch) {
      double sum = 0;
      for (int r = p.row0; r < p.row0 + p.rows; ++r)
        for (int c = col0; c < col0 + p.cols; ++c) sum += obs[(r * 96 + c) * 3 + ch];
      EXPECT_NEAR(achieved[side * 3 + ch], sum / (255.0 * p.rows * p.cols), 1e-5);
    }
  }
  EXPECT_TRUE(env->GoalMatches(achieved, achieved));
  std::vector<float> off = achieved;
  off[4] = std::min(1.0f, off[4] + 0.11f) == off[4] ? off[4] - 0.11f : std::min(1.0f, off[4] + 0.11f);
  EXPECT_FALSE(env->GoalMatches(achieved, off)) << "one patch off by more than epsilon";
}

// The desired distribution: the 12 bright colours.
TEST(Room3dTest, DesiredGoalsAreTheTwelveBrightColours) {
  const auto& bright = Room3dEnv::BrightColours();
  EXPECT_EQ(bright[0], (std::array<float, 3>{1, 0, 0}));
  EXPECT_NEAR(bright[6][0], 0.85f, 1e-6);
  EXPECT_NEAR(bright[6][1], 0.15f, 1e-6);
  auto env = MakeRoom({{"task", "colour_pair"}});
  env->Reset(0);
  Rng rng(1);
  std::vector<float> g(6);
  for (int i = 0; i < 100; ++i) {
    env->SampleDesiredGoal(rng, g);
    for (int k = 0; k < 6; k += 3) {
      const std::array<float, 3> c = {g[k], g[k + 1], g[k + 2]};
      EXPECT_NE(std::find(bright.begin(), bright.end(), c), bright.end());
    }
  }
}

// An actor's oracle source needs a goal in every episode: a lone pillow pairs with itself.
TEST(Room3dTest, OracleAlwaysHasAGoal) {
  auto env = MakeRoom({{"task", "colour_pair"}, {"pillows", "1"}, {"height", "24"}, {"width", "32"}});
  std::vector<float> g(6);
  Rng rng(2);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env->Reset(seed);
    ASSERT_TRUE(env->SampleValidGoal(rng, g)) << "seed " << seed;
    EXPECT_EQ(std::vector<float>(g.begin(), g.begin() + 3), std::vector<float>(g.begin() + 3, g.end()));
    const auto top = env->PillowTopColour(0);
    EXPECT_EQ(std::vector<float>(g.begin(), g.begin() + 3), std::vector<float>(top.begin(), top.end()));
  }
}

// oracle_views: goals are colours of whole faces seen from the agent's place, never the colour
// already at the centre, and a scan by turning and looking from there shows each of them.
TEST(Room3dTest, ViewOracleGoalsAreFoundByTurningAndLooking) {
  auto env = MakeRoom({{"oracle_views", "1"}, {"height", "24"}, {"width", "32"}, {"max_steps", "100000"}});
  const float turn = room3d::EffectOf(room3d::kTurnLeftSmall).turn;
  const float look = room3d::EffectOf(room3d::kLookUpSmall).look;
  ASSERT_GT(turn, 0.0f);
  ASSERT_GT(look, 0.0f);
  const int turns = static_cast<int>(std::ceil(360.0f / turn));
  const int looks = static_cast<int>(std::ceil(45.0f / look));
  std::vector<float> goal(3), achieved(3);
  Rng rng(5);
  int found = 0, pillow_tops = 0;
  const int kEpisodes = 12;
  for (int episode = 0; episode < kEpisodes; ++episode) {
    env->Reset(100 + episode);
    ASSERT_TRUE(env->SampleValidGoal(rng, goal));
    ASSERT_TRUE(env->AchievedGoal(achieved));
    EXPECT_FALSE(env->GoalMatches(achieved, goal)) << "episode " << episode << ": the centre shows it already";
    for (int i = 0; i < env->world().num_pillows(); ++i) {
      const auto top = env->PillowTopColour(i);
      pillow_tops += std::vector<float>(top.begin(), top.end()) == goal ? 1 : 0;
    }
    env->SetGoal(goal);
    // Down to the lowest view the oracle draws, then rows upwards, each a full turn.
    bool seen = false;
    auto step = [&](int action) {
      if (seen) return;
      env->Step(action);
      EXPECT_TRUE(env->AchievedGoal(achieved));
      seen = env->GoalMatches(achieved, goal);
    };
    for (int k = 0; k < looks; ++k) step(room3d::kLookDownSmall);
    for (int row = 0; row <= 2 * looks && !seen; ++row) {
      for (int t = 0; t < turns; ++t) step(room3d::kTurnLeftSmall);
      step(room3d::kLookUpSmall);
    }
    found += seen ? 1 : 0;
  }
  EXPECT_EQ(found, kEpisodes);
  EXPECT_LT(pillow_tops, kEpisodes) << "view goals are not only pillow tops";
}

}  // namespace
}  // namespace ssc::env
