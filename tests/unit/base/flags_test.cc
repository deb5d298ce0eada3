#include "common/base/flags.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <vector>

#include "tests/unit/scoped_temp_dir.h"

namespace ssc {
namespace {

Status ParseArgs(Flags& f, std::vector<std::string> args) {
  std::vector<char*> argv;
  static std::string prog = "prog";
  argv.push_back(prog.data());
  for (auto& a : args) argv.push_back(a.data());
  return f.Parse(static_cast<int>(argv.size()), argv.data());
}

// Parses args with stdout captured: the status and what was printed.
std::pair<Status, std::string> ParseCapturing(Flags& f, std::vector<std::string> args) {
  ::testing::internal::CaptureStdout();
  Status s = ParseArgs(f, std::move(args));
  return {s, ::testing::internal::GetCapturedStdout()};
}

TEST(Flags, ParsesValuesSwitchesAndOverrides) {
  Flags f("prog", "test");
  f.Value("id", "0", "actor id").Switch("resume", "resume").Switch("other", "other");
  ASSERT_TRUE(ParseArgs(f, {"--id", "3", "--resume", "--set", "learner.batch_size=4", "--set=experiment.name=x"}).ok());
  EXPECT_EQ(f.Get("id"), "3");
  EXPECT_TRUE(f.Has("resume"));
  EXPECT_FALSE(f.Has("other"));
  EXPECT_EQ(f.overrides(), (std::vector<std::string>{"learner.batch_size=4", "experiment.name=x"}));
  auto cfg = f.LoadConfig();
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->Int("learner.batch_size"), 4);
  EXPECT_EQ(cfg->Str("experiment.name"), "x");
}

TEST(Flags, DefaultsEqualsFormAndLastValueWins) {
  Flags f("prog", "test");
  f.Value("id", "7", "actor id").Value("seed", "1", "seed");
  ASSERT_TRUE(ParseArgs(f, {"--seed=5", "--seed", "-2"}).ok());
  EXPECT_EQ(f.Get("id"), "7");
  EXPECT_EQ(f.Get("seed"), "-2");
}

TEST(Flags, RepeatedSetKeepsOrderAndTheLastOverrideWins) {
  Flags f("prog", "test");
  ASSERT_TRUE(ParseArgs(f, {"--set", "learner.batch_size=4", "--set", "learner.batch_size=9"}).ok());
  ASSERT_EQ(f.overrides().size(), 2u);
  auto cfg = f.LoadConfig();
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  EXPECT_EQ(cfg->Int("learner.batch_size"), 9);
}

TEST(Flags, UnknownFlagIsAnErrorNamingIt) {
  Flags f("prog", "test");
  Status s = ParseArgs(f, {"--bogus", "1"});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("--bogus"), std::string::npos) << s.message();
  Status eq = ParseArgs(f, {"--bogus2=1"});
  ASSERT_FALSE(eq.ok());
  EXPECT_NE(eq.message().find("'--bogus2'"), std::string::npos) << eq.message();
  EXPECT_EQ(ExitWithError("prog", s), 2);
}

TEST(Flags, PositionalArgumentsOnlyWhenAllowed) {
  Flags strict("prog", "test");
  Status s = ParseArgs(strict, {"file.jsonl"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("file.jsonl"), std::string::npos);
  Flags loose("prog", "test");
  loose.Value("out", "", "out").AllowPositional();
  ASSERT_TRUE(ParseArgs(loose, {"a", "--out", "x.png", "b"}).ok());
  EXPECT_EQ(loose.positional(), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(loose.Get("out"), "x.png");
  EXPECT_FALSE(ParseArgs(loose, {"a", "--nope"}).ok());
}

TEST(Flags, MissingValueIsAnError) {
  Flags f("prog", "test");
  EXPECT_FALSE(ParseArgs(f, {"--config"}).ok());
}

TEST(Flags, HelpPrintsUsageAndExitsZero) {
  Flags f("prog", "a test program");
  f.Value("id", "0", "actor id").Switch("resume", "resume from a checkpoint");
  auto [s, out] = ParseCapturing(f, {"--help"});
  EXPECT_EQ(s.code(), StatusCode::kCancelled);
  EXPECT_EQ(ExitWithError("prog", s), 0);
  for (const char* want : {"a test program", "--config", "--set", "--print-config", "--get", "--id", "--resume",
                           "resume from a checkpoint"}) {
    EXPECT_NE(out.find(want), std::string::npos) << want << " missing from:\n" << out;
  }
  EXPECT_EQ(out, f.Usage());
}

TEST(Flags, PrintConfigPrintsTheEffectiveConfigAndExitsZero) {
  const test_util::ScopedTempDir tmp;
  const std::string path = tmp.File("flags_test.yaml");
  std::ofstream(path) << "experiment:\n  name: from_file\nlearner:\n  batch_size: 8\n";
  Flags f("prog", "test");
  auto [s, out] = ParseCapturing(f, {"--config", path, "--set", "learner.batch_size=3", "--print-config"});
  EXPECT_EQ(s.code(), StatusCode::kCancelled) << s.message();
  auto want = Config::LoadFile(path, {"learner.batch_size=3"});
  ASSERT_TRUE(want.ok());
  EXPECT_EQ(out, want->DumpWithDocs());
  // Each value with its key's meaning.
  EXPECT_NE(out.find("experiment.name: from_file  # experiment name: "), std::string::npos) << out;
  EXPECT_NE(out.find("learner.batch_size: 3  # trajectories per update"), std::string::npos) << out;
  EXPECT_NE(out.find("solver.lstm: 256  # LSTM hidden units\n"), std::string::npos) << out;
}

TEST(Flags, GetPrintsOneValuePerKey) {
  Flags f("prog", "test");
  auto [s, out] = ParseCapturing(f, {"--set", "experiment.name=abc", "--get", "experiment.name", "--get",
                                     "learner.batch_size"});
  EXPECT_EQ(s.code(), StatusCode::kCancelled) << s.message();
  EXPECT_EQ(out, "abc\n" + std::to_string(Config().Int("learner.batch_size")) + "\n");
}

TEST(Flags, GetOfAnUnknownKeyAndABadConfigAreErrors) {
  Flags f("prog", "test");
  auto [s, out] = ParseCapturing(f, {"--get", "learner.nope"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.code(), StatusCode::kCancelled);
  EXPECT_NE(s.message().find("learner.nope"), std::string::npos);
  EXPECT_EQ(out, "");
  Flags g("prog", "test");
  auto [bad, printed] = ParseCapturing(g, {"--set", "learner.batch_size=many", "--print-config"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.code(), StatusCode::kCancelled);
  EXPECT_EQ(printed, "");
}

TEST(Flags, PrintConfigAndGetTogetherAreAnError) {
  Flags f("prog", "test");
  auto [s, out] = ParseCapturing(f, {"--print-config", "--get", "experiment.name"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.code(), StatusCode::kCancelled);
  EXPECT_EQ(out, "");
}

TEST(FlagsDeathTest, RedeclaringAFlagOrAReservedOneIsAProgrammerError) {
  Flags f("prog", "test");
  f.Value("id", "0", "id");
  EXPECT_DEATH(f.Value("id", "1", "again"), "--id");
  EXPECT_DEATH(f.Switch("set", "mine"), "--set");
  EXPECT_DEATH(f.Switch("help", "mine"), "--help");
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
