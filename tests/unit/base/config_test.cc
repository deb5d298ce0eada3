#include "common/base/config.h"

#include <gtest/gtest.h>

namespace ssc {
namespace {

TEST(Config, DefaultsComeFromTheSchema) {
  Config c;
  EXPECT_EQ(c.Int("learner.batch_size"), 16);
  EXPECT_DOUBLE_EQ(c.Float("learner.discount"), 0.99);
  EXPECT_EQ(c.IntList("solver.channels"), (std::vector<int64_t>{16, 32, 32}));
}

TEST(Config, NestedYamlFlattensAndOverridesWin) {
  auto c = Config::FromYaml("experiment:\n  name: exp1\nlearner:\n  batch_size: 4\nsolver:\n  channels: [8, 8]\n",
                            {"learner.batch_size=7"});
  ASSERT_TRUE(c.ok()) << c.status().message();
  EXPECT_EQ(c->Str("experiment.name"), "exp1");
  EXPECT_EQ(c->Int("learner.batch_size"), 7);
  EXPECT_EQ(c->IntList("solver.channels"), (std::vector<int64_t>{8, 8}));
}

TEST(Config, UnknownKeyIsAnErrorNamingIt) {
  auto c = Config::FromYaml("learner:\n  batchsize: 4\n");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("learner.batchsize"), std::string::npos);
  auto o = Config::FromYaml("", {"nope.key=1"});
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.status().message().find("nope.key"), std::string::npos);
}

TEST(Config, WrongTypeIsAnError) {
  auto c = Config::FromYaml("learner:\n  batch_size: many\n");
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.status().message().find("learner.batch_size"), std::string::npos);
  EXPECT_FALSE(Config::FromYaml("", {"learner.discount=nan"}).ok());
  EXPECT_FALSE(Config::FromYaml("", {"learner.batch_size"}).ok());
}

TEST(Config, OpenMapAcceptsSubKeys) {
  auto c = Config::FromYaml("env:\n  name: alchemy\n  params:\n    objects: 4\n    epsilon: 0.1\n");
  ASSERT_TRUE(c.ok()) << c.status().message();
  auto m = c->Map("env.params");
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m["objects"], "4");
}

TEST(Config, RangesAndAllowedValuesAreCheckedWithTheKeyNamed) {
  auto bad = Config::FromYaml("", {"learner.batch_size=0"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("learner.batch_size"), std::string::npos);
  EXPECT_NE(bad.status().message().find("[1,4096]"), std::string::npos);
  EXPECT_TRUE(Config::FromYaml("", {"learner.batch_size=4096"}).ok());
  EXPECT_FALSE(Config::FromYaml("", {"learner.batch_size=4097"}).ok());
  // Open bounds exclude the value itself.
  EXPECT_FALSE(Config::FromYaml("", {"learner.rmsprop_decay=1"}).ok());
  EXPECT_TRUE(Config::FromYaml("", {"learner.rmsprop_decay=0.999"}).ok());
  EXPECT_FALSE(Config::FromYaml("", {"metrics.report_interval_s=0"}).ok());
  // Lists: every element.
  EXPECT_FALSE(Config::FromYaml("solver:\n  channels: [8, 0]\n").ok());
  // Strings: one of the listed values, the list shown.
  auto src = Config::FromYaml("", {"setter.conditioning=resize8"});
  ASSERT_FALSE(src.ok());
  EXPECT_NE(src.status().message().find("setter.conditioning"), std::string::npos);
  EXPECT_NE(src.status().message().find("none|resize4|resnet"), std::string::npos);
  EXPECT_TRUE(Config::FromYaml("", {"setter.conditioning=resize4"}).ok());
}

TEST(Config, EveryDefaultSatisfiesItsConstraint) {
  for (const ConfigKey& k : ConfigSchema()) {
    if (k.type == ConfigType::kOpenMap) continue;
    EXPECT_TRUE(CheckConstraint(k, k.default_value).ok()) << k.key << " default " << k.default_value;
  }
}

TEST(Config, InvalidYamlIsAnError) {
  EXPECT_FALSE(Config::FromYaml("a: [1, 2\n").ok());
  EXPECT_FALSE(Config::LoadFile("/nonexistent/file.yaml").ok());
}

}  // namespace
}  // namespace ssc
