#include <gtest/gtest.h>

#include "env/env.h"

namespace ssc::env {
namespace {

TEST(RegistryTest, BuiltinsAreRegisteredInATestBinary) {
  const auto names = RegisteredEnvs();
  for (const char* n : {"alchemy", "location2d", "trivial"})
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
}

TEST(RegistryTest, UnknownEnvListsTheRegisteredOnes) {
  auto env = MakeEnv("nope", {});
  ASSERT_FALSE(env.ok());
  EXPECT_NE(env.status().message().find("unknown env 'nope'"), std::string::npos);
  EXPECT_NE(env.status().message().find("alchemy"), std::string::npos);
}

TEST(RegistryTest, UnknownParamNamesItAndListsValidOnes) {
  auto env = MakeEnv("alchemy", {{"colours", "3"}});
  ASSERT_FALSE(env.ok());
  const std::string& m = env.status().message();
  EXPECT_NE(m.find("'colours'"), std::string::npos) << m;
  EXPECT_NE(m.find("epsilon"), std::string::npos) << m;
  EXPECT_NE(m.find("objects"), std::string::npos) << m;
}

TEST(RegistryTest, BadValueNamesParamAndRange) {
  auto env = MakeEnv("alchemy", {{"objects", "9"}});
  ASSERT_FALSE(env.ok());
  EXPECT_NE(env.status().message().find("param 'objects': '9'"), std::string::npos) << env.status().message();
  auto env2 = MakeEnv("location2d", {{"size", "abc"}});
  ASSERT_FALSE(env2.ok());
  EXPECT_NE(env2.status().message().find("'abc'"), std::string::npos);
  // room must fit in the box
  EXPECT_FALSE(MakeEnv("location2d", {{"size", "8"}, {"room", "10"}}).ok());
}

TEST(RegistryTest, ParamsReachTheEnv) {
  auto env = MakeEnv("alchemy", {{"max_steps", "7"}});
  ASSERT_TRUE(env.ok());
  EXPECT_EQ((*env)->spec().max_steps, 7);
  auto loc = MakeEnv("location2d(size=20, cell_px=1)");
  ASSERT_TRUE(loc.ok()) << loc.status().message();
  EXPECT_EQ((*loc)->spec().height, 20);
  EXPECT_EQ((*loc)->spec().goal.high[0], 20.0f);
  EXPECT_FALSE(MakeEnv("alchemy(objects)").ok());
  EXPECT_FALSE(MakeEnv("alchemy(objects=3").ok());
}

class CountingEnv : public Env {
 public:
  CountingEnv() : Env(EnvSpec{"counting", 1, 1, 1, 1, GoalSpace{1, {0}, {1}}, 3}) {}

 protected:
  void DoReset(Rng&) override {}
  void DoStep(int) override {}
  void DoObserve(std::span<uint8_t> out) const override { out[0] = 0; }
  bool DoAchievedGoal(std::span<float>) const override { return false; }
  bool DoGoalMatches(std::span<const float>, std::span<const float>) const override { return false; }
  bool DoSampleValidGoal(Rng&, std::span<float>) const override { return false; }
  void DoSampleDesiredGoal(Rng&, std::span<float> out) const override { out[0] = 0; }
  void DoSampleEvalGoal(Rng&, std::span<float> out) const override { out[0] = 0; }
};

TEST(RegistryTest, RuntimeRegistrationAndDuplicateCheck) {
  RegisterEnv({"counting", "test env", {}, [](const EnvParams&) -> Result<std::unique_ptr<Env>> {
                 return std::unique_ptr<Env>(new CountingEnv());
               }});
  auto env = MakeEnv("counting", {});
  ASSERT_TRUE(env.ok());
  // The base truncates at max_steps.
  (*env)->Reset(0);
  const float g = 0.5f;
  (*env)->SetGoal({&g, 1});
  EXPECT_FALSE((*env)->Step(0).done);
  EXPECT_FALSE((*env)->Step(0).done);
  const StepResult r = (*env)->Step(0);
  EXPECT_TRUE(r.done);
  EXPECT_TRUE(r.truncated);
  EXPECT_DEATH((*env)->Step(0), "Step after the episode ended");
  EXPECT_DEATH(RegisterEnv({"counting", "", {}, [](const EnvParams&) -> Result<std::unique_ptr<Env>> {
                              return std::unique_ptr<Env>(new CountingEnv());
                            }}),
               "registered twice");
}

TEST(RegistryTest, StepWithoutGoalIsAProgrammerError) {
  auto env = MakeEnv("trivial", {});
  ASSERT_TRUE(env.ok());
  (*env)->Reset(0);
  EXPECT_DEATH((*env)->Step(0), "without a goal");
}

}  // namespace
}  // namespace ssc::env
