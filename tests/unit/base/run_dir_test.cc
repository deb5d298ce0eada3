#include "common/base/run_dir.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/unit/scoped_temp_dir.h"

namespace ssc {
namespace {

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(MetricsWriter, ReopeningAfterAKillMidLineCutsThePartialLine) {
  const test_util::ScopedTempDir tmp;
  const std::string path = tmp.File("ssc_metrics_partial.jsonl");
  std::ofstream(path) << "{\"a\":1}\n{\"b\":2}\n{\"c\":";  // killed while writing the third record
  {
    auto w = MetricsWriter::Open(path);
    ASSERT_TRUE(w.ok()) << w.status().message();
    w->Write(JsonObject().Add("d", 4));
  }
  const std::string text = Slurp(path);
  EXPECT_EQ(text.rfind("{\"a\":1}\n{\"b\":2}\n{\"t\":", 0), 0u) << text;
  EXPECT_NE(text.find("\"d\":4}\n"), std::string::npos) << text;
  EXPECT_EQ(text.find("{\"c\":"), std::string::npos) << text;
}

TEST(MetricsWriter, ACompleteFileIsAppendedToUnchanged) {
  const test_util::ScopedTempDir tmp;
  const std::string path = tmp.File("ssc_metrics_complete.jsonl");
  std::ofstream(path) << "{\"a\":1}\n";
  {
    auto w = MetricsWriter::Open(path);
    ASSERT_TRUE(w.ok());
    w->Write(JsonObject().Add("b", 2));
  }
  const std::string text = Slurp(path);
  EXPECT_EQ(text.rfind("{\"a\":1}\n{\"t\":", 0), 0u) << text;
  // A file that is one partial line only is emptied.
  std::ofstream(path) << "{\"x";
  { ASSERT_TRUE(MetricsWriter::Open(path).ok()); }
  EXPECT_EQ(Slurp(path), "");
}

}  // namespace
}  // namespace ssc
