#include "deploy/plot/metrics_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>

namespace ssc::plot {
namespace {

std::string WriteFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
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
  const std::string path = WriteFile("metrics_truncated.jsonl", "{\"frames\":1}\n\n{\"frames\":2}\n{\"frames\":3,\"loss\":{\"to");
  auto r = ReadMetricsFile(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].at("frames"), 2);
  std::remove(path.c_str());
}

TEST(ReadMetricsFile, BadLineIsAnErrorNamingFileAndLine) {
  const std::string path = WriteFile("metrics_bad.jsonl", "{\"frames\":1}\n{\"frames\":}\n{\"frames\":3}\n");
  auto r = ReadMetricsFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path + ":2:"), std::string::npos) << r.status().message();
  std::remove(path.c_str());
}

TEST(ReadMetricsFile, CompleteButMalformedLastLineIsAnError) {
  // Cut short is skipped; a finished line that is wrong is not a kill mid-write.
  const std::string path = WriteFile("metrics_bad_last.jsonl", "{\"frames\":1}\n{\"frames\":2} trailing\n");
  auto r = ReadMetricsFile(path);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find(path + ":2:"), std::string::npos) << r.status().message();
  std::remove(path.c_str());
}

TEST(ReadMetricsFile, MissingFileIsNotFound) {
  auto r = ReadMetricsFile(::testing::TempDir() + "/no_such_metrics.jsonl");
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

}  // namespace
}  // namespace ssc::plot
