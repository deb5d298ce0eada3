#include "deploy/tools/metrics_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

#include "tests/unit/scoped_temp_dir.h"

namespace ssc::plot {
namespace {

std::string WriteFile(const test_util::ScopedTempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(ParseMetricsLine, FlattensNestedObjectsAndSkipsNonNumbers) {
  auto r = ParseMetricsLine(
      R"({"t":1.5,"frames":1000,"loss":{"total":0.25,"parts":{"policy":-1e-3}},"ok":true,"off":false,)"
      R"("name":"x","lags":[1,2],"none":null})");
  ASSERT_TRUE(r.ok()) << r.status().message();
  const Record want = {{"t", 1.5},           {"frames", 1000}, {"loss.total", 0.25},
                       {"loss.parts.policy", -1e-3}, {"ok", 1.0},      {"off", 0.0}};
  EXPECT_EQ(*r, want);
}

TEST(ParseMetricsLine, BadLineIsAnErrorNamingTheColumn) {
  auto r = ParseMetricsLine(R"({"a":1,"b":x})");
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("column 12"), std::string::npos) << r.status().message();
  EXPECT_FALSE(ParseMetricsLine("[1,2]").ok());  // not an object
  EXPECT_FALSE(ParseMetricsLine(R"({"a":1} {"b":2})").ok());
}

TEST(ReadMetricsFile, SkipsBlankLinesAndATruncatedLastLine) {
  const test_util::ScopedTempDir tmp;
  const std::string path = WriteFile(tmp, "metrics_truncated.jsonl", "{\"frames\":1}\n\n{\"frames\":2}\n{\"frames\":3,\"loss\":{\"to");
  auto r = ReadMetricsFile(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].at("frames"), 2);
}

TEST(ReadMetricsFile, BadLineIsAnErrorNamingFileAndLine) {
  const test_util::ScopedTempDir tmp;
  const std::string path = WriteFile(tmp, "metrics_bad.jsonl", "{\"frames\":1}\n{\"frames\":}\n{\"frames\":3}\n");
  auto r = ReadMetricsFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path + ":2:"), std::string::npos) << r.status().message();
}

TEST(ReadMetricsFile, CompleteButMalformedLastLineIsAnError) {
  const test_util::ScopedTempDir tmp;
  // Cut short is skipped; a finished line that is wrong is not a kill mid-write.
  const std::string path = WriteFile(tmp, "metrics_bad_last.jsonl", "{\"frames\":1}\n{\"frames\":2} trailing\n");
  auto r = ReadMetricsFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path + ":2:"), std::string::npos) << r.status().message();
}

TEST(ReadMetricsFile, MissingFileIsNotFound) {
  const test_util::ScopedTempDir tmp;
  auto r = ReadMetricsFile(tmp.File("no_such_metrics.jsonl"));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), StatusCode::kNotFound);
}

TEST(KeepNewestRun, DropsEarlierRunsOfAnAppendedFile) {
  std::vector<Record> r = {{{"frames", 10}}, {{"frames", 20}}, {{"other", 1}}, {{"frames", 5}}, {{"frames", 15}}};
  KeepNewestRun(r, "frames");
  ASSERT_EQ(r.size(), 2u);
  EXPECT_EQ(r[0].at("frames"), 5);
  EXPECT_EQ(r[1].at("frames"), 15);
}

TEST(KeepNewestRun, KeepsAResumedRunWhoseCountersContinue) {
  std::vector<Record> r = {{{"frames", 10}}, {{"frames", 20}}, {{"frames", 20}}, {{"frames", 30}}};
  KeepNewestRun(r, "frames");
  EXPECT_EQ(r.size(), 4u);
}

TEST(DefaultXKey, EnvStepsWhereEveryFileHasThemElseUpdatesWithANote) {
  const std::vector<Record> solver = {{{"updates", 1}, {"frames", 320}}, {{"updates", 2}, {"frames", 640}}};
  // The setter learner's lines before they carried frames.
  const std::vector<Record> setter = {{{"updates", 1}, {"judge.loss", 0.5}}};
  std::string note = "stale";
  EXPECT_EQ(DefaultXKey({solver, solver}, {"a.jsonl", "b.jsonl"}, &note), "frames");
  EXPECT_EQ(note, "");
  EXPECT_EQ(DefaultXKey({solver, setter}, {"solver.jsonl", "setter.jsonl"}, &note), "updates");
  EXPECT_EQ(note, "no 'frames' (env steps) in setter.jsonl: x is learner updates");
  // One record with frames is enough (e.g. a newer run appended to an older file).
  const std::vector<Record> mixed = {setter[0], solver[1]};
  EXPECT_EQ(DefaultXKey({mixed}, {"m.jsonl"}, &note), "frames");
}

TEST(AcrossRuns, MeanAndRangeOnTheSpanEveryRunCoversInterpolatingBetweenPoints) {
  // Seed a checkpoints at 0, 10, 20, 30; seed b at 5, 15, 25 (reported at other env steps).
  const Curve a{{0, 10, 20, 30}, {0.0, 0.2, 0.4, 0.6}};
  const Curve b{{5, 15, 25}, {0.3, 0.3, 0.9}};
  const Spread s = AcrossRuns({a, b});
  // Only [5, 25] is covered by both: a's 0 and 30 fall outside.
  const std::vector<double> want_x = {5, 10, 15, 20, 25};
  ASSERT_EQ(s.x, want_x);
  // At 10: a = 0.2, b = 0.3 (between 5 and 15); at 20: a = 0.4, b = 0.6 (halfway 0.3 -> 0.9).
  EXPECT_NEAR(s.mean[1], 0.25, 1e-12);
  EXPECT_NEAR(s.lo[1], 0.2, 1e-12);
  EXPECT_NEAR(s.hi[1], 0.3, 1e-12);
  EXPECT_NEAR(s.mean[3], 0.5, 1e-12);
  EXPECT_NEAR(s.lo[3], 0.4, 1e-12);
  EXPECT_NEAR(s.hi[3], 0.6, 1e-12);
  // At 5: a halfway between 0 and 0.2.
  EXPECT_NEAR(s.lo[0], 0.1, 1e-12);
}

TEST(AcrossRuns, OneRunIsItselfAndDisjointRunsGiveNothing) {
  const Curve a{{0, 10}, {0.5, 0.7}};
  const Spread one = AcrossRuns({a});
  EXPECT_EQ(one.x, a.x);
  EXPECT_EQ(one.mean, a.y);
  EXPECT_EQ(one.lo, a.y);
  EXPECT_EQ(one.hi, a.y);
  EXPECT_TRUE(AcrossRuns({a, Curve{{20, 30}, {0.1, 0.2}}}).x.empty());
  EXPECT_TRUE(AcrossRuns({a, Curve{}}).x.empty());
}

}  // namespace
}  // namespace ssc::plot
