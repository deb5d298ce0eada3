#include "deploy/tools/monitor_table.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <sstream>
#include <string>
#include <vector>

namespace ssc::monitor {
namespace {

using process::LatePeer;
using process::LocalStatus;
using process::PeerStatus;
using process::Roster;

PeerStatus Beat(const std::string& role, uint32_t id, const std::string& host, int64_t pid, const std::string& run_id,
                const process::Vitals& vitals = {}, std::string_view state = process::kRunning,
                std::vector<LatePeer> late = {}, const std::string& last_error = "") {
  LocalStatus l;
  l.experiment = "exp";
  l.run_id = run_id;
  l.started_ms = 100;
  l.state = std::string(state);
  l.vitals = vitals;
  l.late = std::move(late);
  if (!last_error.empty()) l.last_error_age_s = 4.0;
  Result<PeerStatus> p = process::ParseStatus({role, id, host, pid, 65.0, StatusJson(l), last_error});
  EXPECT_TRUE(p.ok());
  return *p;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; in >> f;) out.push_back(f);
  return out;
}

class MonitorTableTest : public ::testing::Test {
 protected:
  void SetUp() override {
    process::Vitals solver{.frames_per_s = 7712.4, .version = 1200, .lag = 1.44, .queue = 3,
                           .rejected = {{"unknown_version", 2}}};
    solver.Headline("eval_success", 0.81);
    process::Vitals setter{.version = 799, .lag = 2.6, .queue = 5000};
    setter.Headline("judge_loss", 0.243).Headline("calibration", {0.14, std::nullopt, 0.71, 0.92});
    roster_.Observe(Beat("actor", 1, "node2", 2223, "a1", {.frames_per_s = 3000.0, .version = 1190}), 0.0);
    roster_.Observe(Beat("solver_learner", 0, "node1", 12345, "sl", solver), 10.0);
    roster_.Observe(Beat("setter_learner", 0, "node1", 12346, "st", setter, process::kRunning, {}, "dropping x y"), 10.0);
    roster_.Observe(Beat("actor", 0, "node2", 2222, "a0", {.version = -1}, process::kWaiting), 10.0);
  }
  Roster roster_;
  const TableInfo info_{.experiment = "exp", .partition = "ssc.exp", .domain = 7, .wall_now = 3600.0 * 12 + 3 * 60 + 4};
};

TEST_F(MonitorTableTest, OneFixedColumnLinePerProcessLearnersFirstAndTheSilentOneLost) {
  const std::vector<std::string> lines = Lines(FormatTable(RowsOf(roster_, /*now=*/10.5), info_));
  ASSERT_GE(lines.size(), 6u);
  EXPECT_EQ(lines[0], "experiment exp partition ssc.exp domain 7 at 12:03:04 UTC: 4 processes, 3 live, 1 lost, 0 stopped");
  EXPECT_EQ(Fields(lines[1]), (std::vector<std::string>{"ROLE", "ID", "HOST", "PID", "UPTIME", "STATE", "SEEN", "FPS",
                                                        "VERSION", "LAG", "QUEUE", "REJECTED", "LAST_ERROR"}));
  EXPECT_EQ(Fields(lines[2]), (std::vector<std::string>{"solver_learner", "0", "node1", "12345", "1m05s", "running",
                                                        "0.5s", "7712", "1200", "1.4", "3", "2", "-"}));
  // The last error is the rest of the line, its age counted from the heartbeat.
  EXPECT_EQ(Fields(lines[3]), (std::vector<std::string>{"setter_learner", "0", "node1", "12346", "1m05s", "running",
                                                        "0.5s", "-", "799", "2.6", "5000", "0", "4.5s", "ago:",
                                                        "dropping", "x", "y"}));
  EXPECT_EQ(Fields(lines[4]), (std::vector<std::string>{"actor", "0", "node2", "2222", "1m05s", "waiting", "0.5s", "-",
                                                        "-1", "-", "-", "0", "-"}));
  // Heard last at 0.0: more than 3 heartbeat periods ago.
  EXPECT_EQ(Fields(lines[5]), (std::vector<std::string>{"actor", "1", "node2", "2223", "1m05s", "lost", "10s", "-", "1190",
                                                        "-", "-", "0", "-"}));
  // Columns line up: every row's second field starts where the header's does.
  const size_t id_col = lines[1].find("ID");
  for (size_t i = 2; i <= 5; ++i) EXPECT_EQ(lines[i].find_first_not_of(' ', lines[i].find(' ')), id_col) << lines[i];
  const std::string text = FormatTable(RowsOf(roster_, 10.5), info_);
  EXPECT_NE(text.find("\nheadline solver_learner: eval_success=0.81\n"), std::string::npos) << text;
  EXPECT_NE(text.find("\nheadline setter_learner: calibration=0.14/-/0.71/0.92 judge_loss=0.243\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("\nrejected solver_learner 0: unknown_version=2\n"), std::string::npos) << text;
}

TEST_F(MonitorTableTest, ALostProcessStaysForeverWithTheTimeSinceItWasHeard) {
  const std::vector<Row> rows = RowsOf(roster_, /*now=*/4000.0);
  ASSERT_EQ(rows.size(), 4u);
  for (const Row& r : rows) {
    EXPECT_EQ(r.state, "lost");
    EXPECT_FALSE(r.live);
  }
  EXPECT_EQ(Fields(Lines(FormatTable(rows, info_))[5])[6], "1h06m");
}

TEST_F(MonitorTableTest, TheWaitingStateSaysWhatFor) {
  roster_.Observe(Beat("actor", 0, "node2", 2222, "a0", {}, process::kWaiting), 11.0);
  process::PeerStatus p = Beat("actor", 0, "node2", 2222, "a0", {}, process::kWaiting);
  p.waiting_for = "solver parameters";
  roster_.Observe(p, 11.0);
  const std::vector<Row> rows = RowsOf(roster_, 11.0);
  EXPECT_EQ(rows[2].state, "waiting:solver_parameters");
}

TEST_F(MonitorTableTest, JsonHasEveryProcessWithItsFigures) {
  const nlohmann::json j = nlohmann::json::parse(TableJson(RowsOf(roster_, 10.5), info_));
  EXPECT_EQ(j["experiment"], "exp");
  EXPECT_EQ(j["domain"], 7);
  ASSERT_EQ(j["processes"].size(), 4u);
  const nlohmann::json& s = j["processes"][0];
  EXPECT_EQ(s["role"], "solver_learner");
  EXPECT_EQ(s["pid"], 12345);
  EXPECT_EQ(s["live"], true);
  EXPECT_EQ(s["version"], 1200);
  EXPECT_EQ(s["rejected"]["unknown_version"], 2);
  EXPECT_DOUBLE_EQ(s["headline"]["eval_success"].get<double>(), 0.81);
  EXPECT_EQ(j["processes"][3]["state"], "lost");
  EXPECT_TRUE(j["processes"][1]["fps"].is_null());
}

}  // namespace
}  // namespace ssc::monitor
