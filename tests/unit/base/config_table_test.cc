#include "common/base/config_table.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

namespace ssc {
namespace {

enum class Mode { kFast, kExact };

struct Inner {
  float weight = 0.25f;
  std::optional<float> clip = 1.0f;
};

struct Options {
  int count = 3;
  int64_t steps = 5000000000;
  double rate = 0.0002;
  bool enabled = true;
  std::string name = "x";
  std::vector<int> sizes = {16, 32};
  std::vector<double> bounds = {0.5, 1.5};
  Mode mode = Mode::kExact;
  Inner inner;
  std::string source = "alpha";
};

// Names a registry would fill at static initialisation, after the table was declared.
std::vector<std::string>& SourceNames() {
  static std::vector<std::string> names = {"alpha", "beta"};
  return names;
}

ConfigTable<Options> OptionsTable() {
  return ConfigTable<Options>("test options")
      .Field("t.count", &Options::count, InRange("[1,10]"), "how many")
      .Field("t.steps", &Options::steps, InRange("[0,inf]"), "steps")
      .Field("t.rate", &Options::rate, InRange("(0,1)"), "learning rate")
      .Field("t.enabled", &Options::enabled, "on or off")
      .Field("t.name", &Options::name, "a name")
      .Field("t.sizes", &Options::sizes, InRange("[1,64]"), "widths")
      .Field("t.bounds", &Options::bounds, "bounds")
      .Enum("t.mode", &Options::mode, {{"fast", Mode::kFast}, {"exact", Mode::kExact}}, "the mode")
      .Field("t.weight", Member(&Options::inner, &Inner::weight), InRange("[0,1]"), "a nested member")
      .Field("t.clip", Member(&Options::inner, &Inner::clip), InRange("(0,inf)"), "a nested optional")
      .Field("t.source", &Options::source, Choices([] { return SourceNames(); }), "a registered name")
      .Key("t.plain", 7, InRange("[0,100]"), "fills no struct")
      .OpenMap("t.params", "sub-keys for someone else");
}

// A registry of the test table alone (the global one is tested below).
class TestRegistry : public ConfigRegistry {
 public:
  TestRegistry() { Add("test options", OptionsTable().keys()); }
};

TEST(ConfigTable, DefaultsComeFromTheStructAndReadBackUnchanged) {
  const TestRegistry registry;
  ASSERT_TRUE(registry.status().ok());
  const Config cfg(registry);
  // The defaults' text, as --print-config shows them.
  EXPECT_EQ(cfg.Int("t.count"), 3);
  EXPECT_EQ(cfg.Dump().find("t.rate: 0.0002\n") != std::string::npos, true) << cfg.Dump();
  EXPECT_EQ(cfg.Str("t.mode"), "exact");
  EXPECT_EQ(cfg.Dump().find("t.sizes: 16,32\n") != std::string::npos, true) << cfg.Dump();
  EXPECT_EQ(cfg.Dump().find("t.weight: 0.25\n") != std::string::npos, true) << cfg.Dump();
  EXPECT_EQ(cfg.Int("t.plain"), 7);
  auto o = OptionsTable().Read(cfg);
  ASSERT_TRUE(o.ok()) << o.status().message();
  const Options d;
  EXPECT_EQ(o->count, d.count);
  EXPECT_EQ(o->steps, d.steps);
  EXPECT_EQ(o->rate, d.rate);
  EXPECT_EQ(o->enabled, d.enabled);
  EXPECT_EQ(o->sizes, d.sizes);
  EXPECT_EQ(o->bounds, d.bounds);
  EXPECT_EQ(o->mode, d.mode);
  EXPECT_EQ(o->inner.weight, d.inner.weight);
  EXPECT_EQ(o->inner.clip, d.inner.clip);
}

TEST(ConfigTable, ValuesSetInTheConfigFillTheStruct) {
  const TestRegistry registry;
  auto cfg = Config::FromYaml(registry, "t:\n  count: 9\n  sizes: [4, 8, 64]\n  mode: fast\n",
                              {"t.rate=0.5", "t.enabled=false", "t.name=y", "t.weight=1", "t.clip=2.5", "t.source=beta",
                               "t.bounds=-1,2", "t.steps=0", "t.params.anything=3"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  auto o = OptionsTable().Read(*cfg);
  ASSERT_TRUE(o.ok()) << o.status().message();
  EXPECT_EQ(o->count, 9);
  EXPECT_EQ(o->steps, 0);
  EXPECT_DOUBLE_EQ(o->rate, 0.5);
  EXPECT_FALSE(o->enabled);
  EXPECT_EQ(o->name, "y");
  EXPECT_EQ(o->sizes, (std::vector<int>{4, 8, 64}));
  EXPECT_EQ(o->bounds, (std::vector<double>{-1, 2}));
  EXPECT_EQ(o->mode, Mode::kFast);
  EXPECT_FLOAT_EQ(o->inner.weight, 1.f);
  ASSERT_TRUE(o->inner.clip.has_value());
  EXPECT_FLOAT_EQ(*o->inner.clip, 2.5f);
  EXPECT_EQ(o->source, "beta");
  // ReadInto sets what the table binds and leaves the rest.
  Options mine;
  mine.name = "kept";
  const auto count_only = ConfigTable<Options>("count only").Field("t.count", &Options::count, "how many");
  ASSERT_TRUE(count_only.ReadInto(*cfg, mine).ok());
  EXPECT_EQ(mine.count, 9);
  EXPECT_EQ(mine.name, "kept");
}

TEST(ConfigTable, ARangeErrorNamesTheKeyAndTheRange) {
  const TestRegistry registry;
  for (const char* bad : {"t.count=0", "t.count=11", "t.rate=1", "t.sizes=4,65", "t.weight=-0.5", "t.plain=101"}) {
    auto cfg = Config::FromYaml(registry, "", {bad});
    ASSERT_FALSE(cfg.ok()) << bad;
    const std::string key = std::string(bad).substr(0, std::string(bad).find('='));
    EXPECT_NE(cfg.status().message().find("'" + key + "'"), std::string::npos) << cfg.status().message();
    EXPECT_NE(cfg.status().message().find("is outside"), std::string::npos) << cfg.status().message();
  }
  auto count = Config::FromYaml(registry, "", {"t.count=0"});
  EXPECT_NE(count.status().message().find("[1,10]"), std::string::npos) << count.status().message();
  // A value beyond its member's type is an error naming the key, not a silent wrap.
  ConfigRegistry wide;
  wide.Add("wide", ConfigTable<Options>("wide").Field("t.count", &Options::count, "no range").keys());
  auto huge = Config::FromYaml(wide, "", {"t.count=4294967297"});
  ASSERT_TRUE(huge.ok()) << huge.status().message();
  auto read = ConfigTable<Options>("wide").Field("t.count", &Options::count, "no range").Read(*huge);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().message().find("t.count"), std::string::npos) << read.status().message();
}

TEST(ConfigTable, AnEnumOrChoiceErrorListsTheChoices) {
  const TestRegistry registry;
  auto mode = Config::FromYaml(registry, "", {"t.mode=slow"});
  ASSERT_FALSE(mode.ok());
  EXPECT_NE(mode.status().message().find("t.mode"), std::string::npos) << mode.status().message();
  EXPECT_NE(mode.status().message().find("fast|exact"), std::string::npos) << mode.status().message();
  auto source = Config::FromYaml(registry, "", {"t.source=gamma"});
  ASSERT_FALSE(source.ok());
  EXPECT_NE(source.status().message().find("alpha|beta"), std::string::npos) << source.status().message();
  // The choices are asked when the value is checked: a name registered later is accepted.
  SourceNames().push_back("gamma");
  EXPECT_TRUE(Config::FromYaml(registry, "", {"t.source=gamma"}).ok());
  SourceNames().pop_back();
}

TEST(ConfigTable, CheckAppliesTheSameRangesToAStructBuiltInCode) {
  const ConfigTable<Options> table = OptionsTable();
  Options o;
  EXPECT_TRUE(table.Check(o).ok());
  o.sizes = {4, 0};
  const Status s = table.Check(o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("t.sizes"), std::string::npos) << s.message();
  o.sizes = {4};
  o.source = "zeta";
  EXPECT_FALSE(table.Check(o).ok());
}

TEST(ConfigTable, AKeyDeclaredTwiceIsAnErrorNamingBothOwners) {
  ConfigRegistry r;
  r.Add("the solver net", PlainConfigTable("the solver net").Key("a.size", 3, "size").keys());
  r.Add("the actor", PlainConfigTable("the actor").Key("a.other", 1, "other").Key("a.size", 4, "size again").keys());
  const Status s = r.status();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("'a.size'"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("the solver net"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("the actor"), std::string::npos) << s.message();
  // Loading any config from such a registry fails with that message.
  auto cfg = Config::FromYaml(r, "");
  ASSERT_FALSE(cfg.ok());
  EXPECT_EQ(cfg.status().message(), s.message());
}

TEST(ConfigTable, UnknownKeysStayErrorsNamingTheKey) {
  const TestRegistry registry;
  auto cfg = Config::FromYaml(registry, "t:\n  countt: 3\n");
  ASSERT_FALSE(cfg.ok());
  EXPECT_NE(cfg.status().message().find("t.countt"), std::string::npos) << cfg.status().message();
}

TEST(ConfigTable, DumpWithDocsPutsEachKeysMeaningBesideItsValue) {
  const TestRegistry registry;
  auto cfg = Config::FromYaml(registry, "", {"t.count=4", "t.params.size=12"});
  ASSERT_TRUE(cfg.ok()) << cfg.status().message();
  const std::string dump = cfg->DumpWithDocs();
  EXPECT_NE(dump.find("t.count: 4  # how many\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("t.plain: 7  # fills no struct\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("t.params.size: 12  # sub-keys for someone else\n"), std::string::npos) << dump;
  // The same lines as Dump(), in the same order, with the docs added.
  std::string stripped;
  for (size_t start = 0; start < dump.size();) {
    const size_t end = dump.find('\n', start);
    const std::string line = dump.substr(start, end - start);
    stripped += line.substr(0, line.find("  # ")) + "\n";
    start = end + 1;
  }
  EXPECT_EQ(stripped, cfg->Dump());
}

// --- the registry every process uses -------------------------------------------------------

TEST(ConfigRegistryGlobal, HoldsEveryComponentsTableWithoutConflicts) {
  ASSERT_TRUE(ConfigRegistry::Global().status().ok()) << ConfigRegistry::Global().status().message();
  // This binary links only ssc::base: the other folders' tables reach it through
  // ssc::config_tables, as they reach every executable.
  for (const char* key : {"experiment.name", "metrics.report_interval_s", "transport.domain_id", "env.name",
                          "env.params", "solver.lstm", "learner.rmsprop_epsilon", "actor.num_envs", "setter.blocks"}) {
    EXPECT_NE(ConfigRegistry::Global().Find(key), nullptr) << key;
  }
  for (const ConfigKey& k : ConfigSchema()) {
    EXPECT_FALSE(k.doc.empty()) << k.key;
    EXPECT_FALSE(k.owner.empty()) << k.key;
  }
}

TEST(ConfigRegistryGlobal, EveryExperimentConfigLoads) {
  namespace fs = std::filesystem;
  const fs::path root = SSC_SOURCE_DIR;
  std::vector<fs::path> files;
  for (const char* dir : {"deploy/experiments", "tests/integration"}) {
    for (const auto& e : fs::recursive_directory_iterator(root / dir)) {
      if (e.path().extension() != ".yaml") continue;
      // A study's study.yaml and its conditions over another config (`extends:`, or a top-level
      // `study:` sizing) are composed by deploy/reproduce.sh before a process reads them;
      // tests/integration/reproduce checks that every composed condition loads.
      std::ifstream in(e.path());
      std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (e.path().filename() == "study.yaml" || text.rfind("extends:", 0) == 0 ||
          text.find("\nextends:") != std::string::npos || text.find("\nstudy:") != std::string::npos)
        continue;
      files.push_back(e.path());
    }
  }
  ASSERT_GE(files.size(), 3u);
  for (const fs::path& f : files) {
    auto cfg = Config::LoadFile(f.string());
    EXPECT_TRUE(cfg.ok()) << f << ": " << cfg.status().message();
  }
}

}  // namespace
}  // namespace ssc
