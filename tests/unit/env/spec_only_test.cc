// A process linking only ssc::env_spec (through a static library, as a learner does) knows
// every env's spec and loads none of the instance side's dependencies.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <string>

#include "tests/unit/env/spec_client.h"

namespace ssc::env {
namespace {

TEST(SpecOnlyTest, EverySpecRegistrarSurvivesTheLink) {
  // Nothing references the per-env *_spec.cc objects by symbol: only the whole-archive link
  // keeps their registrars.
  const auto names = ClientRegisteredEnvSpecs();
  for (const char* n : {"alchemy", "location2d", "room3d", "trivial"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
}

TEST(SpecOnlyTest, FactoriesAndExpertsAreNullWithoutTheImplementations) {
  // Each registration names its env's factory and expert through weak references: this program
  // links none of the implementations, so it links at all only because they resolve to null.
  for (const char* n : {"alchemy", "location2d", "room3d", "trivial"}) {
    EXPECT_FALSE(ClientHasFactory(n)) << n;
    EXPECT_FALSE(ClientHasExpert(n)) << n;
  }
}

TEST(SpecOnlyTest, SpecOfWorksWithoutTheEnvs) {
  auto spec = ClientSpecOf("alchemy(max_steps=30)");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->height, 22);
  EXPECT_EQ(spec->goal.dim, 4);
  EXPECT_EQ(spec->max_steps, 30);
  auto bad = ClientSpecOf("location2d(size=8, room=10)");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("param 'room': '10'"), std::string::npos) << bad.status().message();
  // The 3D room's spec, without Bullet or OSMesa.
  auto room = ClientSpecOf("room3d(task=colour_pair, height=24, width=32)");
  ASSERT_TRUE(room.ok()) << room.status().message();
  EXPECT_EQ(room->height, 24);
  EXPECT_EQ(room->width, 32);
  EXPECT_EQ(room->num_actions, 45);
  EXPECT_EQ(room->goal.dim, 6);
}

// Nor the 3D room's physics or renderer.
TEST(SpecOnlyTest, NoOpenCvBulletOrOsMesaInTheProcess) {
  std::ifstream maps("/proc/self/maps");
  ASSERT_TRUE(maps.good());
  std::string line;
  int mapped = 0;
  while (std::getline(maps, line)) {
    ++mapped;
    for (const char* lib : {"libopencv", "libBullet", "libLinearMath", "libOSMesa"})
      EXPECT_EQ(line.find(lib), std::string::npos) << line;
  }
  EXPECT_GT(mapped, 0);
}

}  // namespace
}  // namespace ssc::env
