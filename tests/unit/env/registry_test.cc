#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>

#include "env/env.h"
#include "env/experts.h"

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
  std::optional<bool> DoIsValidGoal(std::span<const float>) const override { return std::nullopt; }
  void DoSampleDesiredGoal(Rng&, std::span<float> out) const override { out[0] = 0; }
  void DoSampleEvalGoal(Rng&, std::span<float> out) const override { out[0] = 0; }
};

Result<std::unique_ptr<Env>> MakeCounting(const EnvParams&) { return std::unique_ptr<Env>(new CountingEnv()); }
Result<EnvSpec> CountingSpec(const EnvParams&) { return EnvSpec{"counting", 1, 1, 1, 1, GoalSpace{1, {0}, {1}}, 3}; }

TEST(RegistryTest, RuntimeRegistrationAndDuplicateCheck) {
  RegisterEnv({"counting", "test env", {}, &CountingSpec, &MakeCounting, /*expert=*/nullptr});
  auto env = MakeEnv("counting", {});
  ASSERT_TRUE(env.ok());
  auto spec = SpecOf("counting", {});
  ASSERT_TRUE(spec.ok());
  EXPECT_EQ(*spec, (*env)->spec());
  // The base truncates at max_steps.
  (*env)->Reset(0);
  const float g = 0.5f;
  (*env)->SetGoal({&g, 1});
  // No expert in the registration: HasExpert says so and ExpertAction is NotFound.
  EXPECT_FALSE(HasExpert(**env));
  auto action = ExpertAction(**env);
  ASSERT_FALSE(action.ok());
  EXPECT_EQ(action.status().code(), StatusCode::kNotFound);
  EXPECT_NE(action.status().message().find("no scripted expert for env 'counting'"), std::string::npos);
  EXPECT_FALSE((*env)->Step(0).done);
  EXPECT_FALSE((*env)->Step(0).done);
  const StepResult r = (*env)->Step(0);
  EXPECT_TRUE(r.done);
  EXPECT_TRUE(r.truncated);
  EXPECT_DEATH((*env)->Step(0), "Step after the episode ended");
  EXPECT_DEATH(RegisterEnv({"counting", "", {}, &CountingSpec, &MakeCounting, nullptr}),
               "env 'counting' registered twice");
  EXPECT_DEATH(RegisterEnv({"unspecified", "", {}, nullptr, &MakeCounting, nullptr}), "without a spec function");
}

TEST(RegistryTest, EnvWhoseSpecNameDiffersFromItsRegistrationIsAProgrammerError) {
  // In a child process, so "misnamed" stays unregistered for the other tests of this binary.
  EXPECT_DEATH(
      {
        RegisterEnv({"misnamed", "", {}, &CountingSpec, &MakeCounting, nullptr});
        (void)SpecOf("misnamed", {});
      },
      "spec function returned the name 'counting'");
  EXPECT_DEATH(
      {
        RegisterEnv({"misnamed", "", {}, &CountingSpec, &MakeCounting, nullptr});
        (void)MakeEnv("misnamed", {});
      },
      "made an env named 'counting'");
}

TEST(RegistryTest, SpecOnlyEnvCannotBeMadeButHasASpec) {
  // A process that links ssc::env_spec but not an env's implementation (a learner) knows the
  // env's spec, its factory is null; MakeEnv then says the implementation is missing. Run in a
  // child process so "spec_only" stays unregistered for the other tests of this binary.
  EXPECT_EXIT(
      {
        RegisterEnv({"spec_only", "test env", {},
                     [](const EnvParams&) -> Result<EnvSpec> {
                       return EnvSpec{"spec_only", 2, 3, 1, 4, GoalSpace{1, {0}, {1}}, 5};
                     },
                     /*factory=*/nullptr, /*expert=*/nullptr});
        const std::vector<std::string> makeable = RegisteredEnvs();
        if (std::find(makeable.begin(), makeable.end(), "spec_only") != makeable.end()) std::exit(2);
        auto spec = SpecOf("spec_only", {});
        auto env = MakeEnv("spec_only", {});
        std::fprintf(stderr, "spec %s width %d; make: %s\n", spec.ok() ? "ok" : "failed", spec.ok() ? spec->width : 0,
                     env.ok() ? "ok" : env.status().message().c_str());
        std::exit(spec.ok() && !env.ok() && env.status().code() == StatusCode::kNotFound ? 0 : 1);
      },
      ::testing::ExitedWithCode(0),
      "spec ok width 3; make: env 'spec_only' is not linked into this binary \\(learners read specs only");
}

TEST(RegistryTest, SpecOfReadsParamsWithoutAnInstance) {
  auto spec = SpecOf("location2d(size=20, cell_px=1)");
  ASSERT_TRUE(spec.ok()) << spec.status().message();
  EXPECT_EQ(spec->name, "location2d");
  EXPECT_EQ(spec->height, 20);
  EXPECT_EQ(spec->goal.high[0], 20.0f);
  auto alchemy = SpecOf("alchemy", {{"max_steps", "7"}});
  ASSERT_TRUE(alchemy.ok());
  EXPECT_EQ(alchemy->max_steps, 7);
  EXPECT_EQ(alchemy->goal.dim, 4);
  EXPECT_FALSE(SpecOf("alchemy(objects)").ok());
  EXPECT_FALSE(SpecOf("alchemy(objects=3").ok());
}

TEST(RegistryTest, SpecOfAndMakeEnvFailWithTheSameMessage) {
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>> bad = {
      {"nope", {}},
      {"alchemy", {{"colours", "3"}}},
      {"alchemy", {{"objects", "9"}}},
      {"location2d", {{"size", "abc"}}},
      {"location2d", {{"size", "8"}, {"room", "10"}}},
  };
  for (const auto& [name, params] : bad) {
    auto spec = SpecOf(name, params);
    auto env = MakeEnv(name, params);
    ASSERT_FALSE(spec.ok()) << name;
    ASSERT_FALSE(env.ok()) << name;
    EXPECT_EQ(spec.status().code(), env.status().code()) << name;
    EXPECT_EQ(spec.status().message(), env.status().message());
  }
  auto unknown = SpecOf("nope", {});
  EXPECT_NE(unknown.status().message().find("unknown env 'nope' (registered: "), std::string::npos);
  EXPECT_NE(unknown.status().message().find("trivial"), std::string::npos);
}

TEST(RegistryTest, StepWithoutGoalIsAProgrammerError) {
  auto env = MakeEnv("trivial", {});
  ASSERT_TRUE(env.ok());
  (*env)->Reset(0);
  EXPECT_DEATH((*env)->Step(0), "without a goal");
}

}  // namespace
}  // namespace ssc::env
