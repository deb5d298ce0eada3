#include "common/base/flags.h"

#include <gtest/gtest.h>

#include <vector>

namespace ssc {
namespace {

Status ParseArgs(Flags& f, std::vector<std::string> args) {
  std::vector<char*> argv;
  static std::string prog = "prog";
  argv.push_back(prog.data());
  for (auto& a : args) argv.push_back(a.data());
  return f.Parse(static_cast<int>(argv.size()), argv.data());
}

TEST(Flags, ParsesValuesSwitchesAndOverrides) {
  Flags f("prog", "test");
  f.Value("id", "0", "actor id").Switch("resume", "resume");
  ASSERT_TRUE(ParseArgs(f, {"--id", "3", "--resume", "--set", "learner.batch_size=4", "--set=experiment.name=x"}).ok());
  EXPECT_EQ(f.Get("id"), "3");
  EXPECT_TRUE(f.Has("resume"));
  auto cfg = f.LoadConfig();
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->Int("learner.batch_size"), 4);
  EXPECT_EQ(cfg->Str("experiment.name"), "x");
}

TEST(Flags, UnknownFlagIsAnErrorNamingIt) {
  Flags f("prog", "test");
  Status s = ParseArgs(f, {"--bogus", "1"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("--bogus"), std::string::npos);
}

TEST(Flags, MissingValueIsAnError) {
  Flags f("prog", "test");
  EXPECT_FALSE(ParseArgs(f, {"--config"}).ok());
}

TEST(Flags, UnknownConfigKeyViaSetFailsOnLoad) {
  Flags f("prog", "test");
  ASSERT_TRUE(ParseArgs(f, {"--set", "learner.nope=1"}).ok());
  auto cfg = f.LoadConfig();
  ASSERT_FALSE(cfg.ok());
  EXPECT_NE(cfg.status().message().find("learner.nope"), std::string::npos);
}

}  // namespace
}  // namespace ssc
