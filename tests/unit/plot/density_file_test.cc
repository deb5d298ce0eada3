#include "deploy/tools/density_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "tests/unit/scoped_temp_dir.h"

namespace ssc::plot {
namespace {

std::string Line(int64_t step, double v) {
  return "{\"t\":1,\"step\":" + std::to_string(step) + ",\"received\":" + std::to_string(step * 10) +
         ",\"n\":2,\"low\":[0,0],\"high\":[2,2],\"density\":{\"f025\":[" + std::to_string(v) + ",0,0,0],\"f050\":[0,0,0," +
         std::to_string(v) + "]}}\n";
}

std::string WriteFile(const test_util::ScopedTempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.File(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(ReadDensityFile, ReadsEverySnapshotAndSkipsALastLineBeingWritten) {
  const test_util::ScopedTempDir tmp;
  const std::string path = WriteFile(tmp, "density_ok.jsonl", Line(100, 0.5) + Line(200, 0.25) + "{\"step\":300,\"n\":2,\"lo");
  auto r = ReadDensityFile(path);
  ASSERT_TRUE(r.ok()) << r.status().message();
  ASSERT_EQ(r->size(), 2u);
  EXPECT_EQ((*r)[1].step, 200);
  EXPECT_EQ((*r)[1].received, 2000);
  EXPECT_EQ((*r)[1].fs, (std::vector<std::string>{"f025", "f050"}));
  EXPECT_EQ((*r)[1].density[1][3], 0.25);
}

TEST(ReadDensityFile, BadLinesAreErrorsNamingTheLine) {
  const test_util::ScopedTempDir tmp;
  auto r = ReadDensityFile(WriteFile(tmp, "density_bad.jsonl", Line(100, 0.5) + "not json\n" + Line(200, 0.5)));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("density_bad.jsonl:2"), std::string::npos) << r.status().message();
  r = ReadDensityFile(WriteFile(tmp, "density_short.jsonl",
                                "{\"step\":1,\"n\":2,\"low\":[0,0],\"high\":[2,2],\"density\":{\"f025\":[1,2,3]}}\n"));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("not n x n"), std::string::npos) << r.status().message();
  EXPECT_FALSE(ReadDensityFile(WriteFile(tmp, "density_empty.jsonl", "\n")).ok());
  EXPECT_FALSE(ReadDensityFile(tmp.File("no_such_density.jsonl")).ok());
}

// The main job run twice in one run directory: the heat map shows the second run only. A
// resumed run continues the steps and is kept whole.
TEST(KeepNewestDensityRun, DropsEarlierRunsAndKeepsAResumedOne) {
  const test_util::ScopedTempDir tmp;
  auto r = ReadDensityFile(WriteFile(tmp, "density_runs.jsonl", Line(100, 1) + Line(200, 1) + Line(250, 1) +  // run 1
                                                               Line(100, 2) + Line(200, 2) +                 // run 2
                                                               Line(300, 2) + Line(400, 2)));               // resumed
  ASSERT_TRUE(r.ok()) << r.status().message();
  EXPECT_EQ(KeepNewestDensityRun(*r), 3u);
  ASSERT_EQ(r->size(), 4u);
  EXPECT_EQ(r->front().step, 100);
  EXPECT_EQ(r->front().density[0][0], 2);
  EXPECT_EQ(r->back().step, 400);

  // A new run whose first snapshot repeats the step the last run ended on is a new run too.
  r = ReadDensityFile(WriteFile(tmp, "density_repeat.jsonl", Line(100, 1) + Line(200, 1) + Line(200, 2)));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(KeepNewestDensityRun(*r), 2u);
  EXPECT_EQ(r->front().density[0][0], 2);
  // One run: nothing dropped.
  r = ReadDensityFile(WriteFile(tmp, "density_one.jsonl", Line(100, 1) + Line(200, 1)));
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(KeepNewestDensityRun(*r), 0u);
  EXPECT_EQ(r->size(), 2u);
}

}  // namespace
}  // namespace ssc::plot
