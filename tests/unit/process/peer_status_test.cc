#include "common/process/peer_status.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace ssc::process {
namespace {

// A heartbeat as a process sends it, parsed as a peer receives it.
PeerStatus Beat(const std::string& role, uint32_t id, const std::string& run_id, int64_t started_ms,
                std::string_view state = kRunning, std::vector<LatePeer> late = {}, double heartbeat_s = 1.0) {
  LocalStatus l;
  l.experiment = "exp";
  l.run_id = run_id;
  l.started_ms = started_ms;
  l.heartbeat_s = heartbeat_s;
  l.state = std::string(state);
  l.late = std::move(late);
  Result<PeerStatus> p = ParseStatus({role, id, "host" + std::to_string(id), 1000 + id, 5.0, StatusJson(l), ""});
  EXPECT_TRUE(p.ok()) << p.status().message();
  return p.ok() ? *p : PeerStatus{};
}

TEST(PeerStatusTest, TheHeartbeatJsonReadsBackWithEveryFigure) {
  LocalStatus l;
  l.experiment = "exp";
  l.run_id = "00000000000000ab";
  l.started_ms = 1700000000123;
  l.heartbeat_s = 0.5;
  l.state = std::string(kWaiting);
  l.waiting_for = "solver parameters";
  l.vitals = Vitals{.frames_per_s = 7712.5, .version = 1200, .lag = 1.4, .queue = 3, .rejected = {{"unknown_version", 2}}};
  l.vitals.Headline("eval_success", 0.81).Headline("calibration", {0.25, std::nullopt, 0.75, 1.0});
  l.dds_rejected = {{"old_sequence", 3}, {"unknown_version", 1}};
  l.last_error_age_s = 12.0;
  Result<PeerStatus> p = ParseStatus({"solver_learner", 0, "node1", 42, 61.0, StatusJson(l), "dropping x"});
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->role, "solver_learner");
  EXPECT_EQ(p->host, "node1");
  EXPECT_EQ(p->pid, 42);
  EXPECT_EQ(p->experiment, "exp");
  EXPECT_EQ(p->run_id, "00000000000000ab");
  EXPECT_EQ(p->started_ms, 1700000000123);
  EXPECT_DOUBLE_EQ(p->heartbeat_s, 0.5);
  EXPECT_EQ(p->state, kWaiting);
  EXPECT_EQ(p->waiting_for, "solver parameters");
  EXPECT_DOUBLE_EQ(p->frames_per_s.value_or(-1), 7712.5);
  EXPECT_EQ(p->version.value_or(-1), 1200);
  EXPECT_DOUBLE_EQ(p->lag.value_or(-1), 1.4);
  EXPECT_EQ(p->queue.value_or(-1), 3);
  // The role's own rejects and the DDS validators' add up by reason.
  EXPECT_EQ(p->rejected.at("unknown_version"), 3);
  EXPECT_EQ(p->rejected.at("old_sequence"), 3);
  EXPECT_EQ(p->rejected_total, 6);
  EXPECT_EQ(p->headline_json, R"({"calibration":[0.25,null,0.75,1],"eval_success":0.81})");
  EXPECT_DOUBLE_EQ(p->last_error_age_s.value_or(-1), 12.0);
  EXPECT_EQ(p->last_error, "dropping x");
}

TEST(PeerStatusTest, AbsentFiguresStayAbsentAndForeignJsonIsAnError) {
  LocalStatus l;
  l.run_id = "1";
  Result<PeerStatus> p = ParseStatus({"actor", 1, "h", 1, 0.0, StatusJson(l), ""});
  ASSERT_TRUE(p.ok());
  EXPECT_FALSE(p->frames_per_s || p->version || p->lag || p->queue || p->last_error_age_s);
  EXPECT_FALSE(ParseStatus({"actor", 1, "h", 1, 0.0, "{\"beats\":3}", ""}).ok());  // dds_probe's
  EXPECT_FALSE(ParseStatus({"actor", 1, "h", 1, 0.0, "not json", ""}).ok());
}

TEST(PeerStatusTest, MergeKeepsHeadlineFiguresANewReportLacks) {
  Vitals v;
  v.Headline("eval_success", 0.5).Headline("judge_loss", 0.3);
  Vitals next{.frames_per_s = 10.0};
  next.Headline("judge_loss", 0.2);
  v.Merge(next);
  EXPECT_DOUBLE_EQ(v.frames_per_s.value_or(-1), 10.0);
  ASSERT_EQ(v.headline.size(), 2u);
  EXPECT_EQ(v.headline[0], (std::pair<std::string, std::string>("judge_loss", "0.2")));
  EXPECT_EQ(v.headline[1], (std::pair<std::string, std::string>("eval_success", "0.5")));
}

TEST(RosterTest, AProcessIsLostAfterThreeSilentHeartbeatPeriodsAndNeverDropped) {
  Roster r("self");
  r.Observe(Beat("actor", 0, "a0", 100), /*now=*/10.0);
  r.Observe(Beat("actor", 1, "a1", 100, kRunning, {}, /*heartbeat_s=*/2.0), 10.0);
  ASSERT_EQ(r.Entries(10.0).size(), 2u);
  const Roster::Entry* a0 = r.Find("a0");
  const Roster::Entry* a1 = r.Find("a1");
  EXPECT_EQ(r.Of(*a0, 13.0), Roster::Liveness::kLive);  // 3 periods exactly
  EXPECT_EQ(r.Of(*a0, 13.1), Roster::Liveness::kLost);
  EXPECT_EQ(r.Of(*a1, 15.9), Roster::Liveness::kLive);  // its own, longer period
  EXPECT_EQ(r.Of(*a1, 16.1), Roster::Liveness::kLost);
  EXPECT_EQ(r.Entries(1e6).size(), 2u);
  EXPECT_EQ(r.Of(*r.Find("a0"), 1e6), Roster::Liveness::kLost);
}

TEST(RosterTest, OwnHeartbeatsAndRefusedLearnersAreNotListed) {
  Roster r("self");
  r.Observe(Beat("solver_learner", 0, "self", 100), 1.0);
  r.Observe(Beat("solver_learner", 0, "second", 200, kStarting), 1.0);
  EXPECT_NE(r.Find("second"), nullptr);
  r.Observe(Beat("solver_learner", 0, "second", 200, kRefused), 2.0);
  EXPECT_EQ(r.size(), 0u);
  // A late report of the refused one does not bring it back.
  r.Observe(Beat("actor", 3, "a3", 100, kRunning, {{Beat("solver_learner", 0, "second", 200, kStarting), 1.0}}), 3.0);
  EXPECT_EQ(r.size(), 1u);
  EXPECT_EQ(r.Find("second"), nullptr);
}

TEST(RosterTest, AStoppedProcessIsStoppedNotLost) {
  Roster r;
  r.Observe(Beat("actor", 0, "a0", 100), 1.0);
  r.Observe(Beat("actor", 0, "a0", 100, kStopped), 2.0);
  EXPECT_EQ(r.Of(*r.Find("a0"), 100.0), Roster::Liveness::kStopped);
}

TEST(RosterTest, LatePeersReportedByOthersAppearWithTheirAge) {
  // A monitor started after actor 1 died hears only actor 0, whose heartbeat lists actor 1 as
  // not heard for 5 s.
  Roster sender("a0");
  sender.Observe(Beat("actor", 1, "a1", 100), 10.0);
  EXPECT_TRUE(sender.Late(11.0).empty());  // 1 s: not late yet
  const std::vector<LatePeer> late = sender.Late(15.0);
  ASSERT_EQ(late.size(), 1u);
  EXPECT_EQ(late[0].status.run_id, "a1");
  EXPECT_DOUBLE_EQ(late[0].age_s, 5.0);

  Roster monitor;
  monitor.Observe(Beat("actor", 0, "a0", 100, kRunning, late), /*now=*/100.0);
  const Roster::Entry* a1 = monitor.Find("a1");
  ASSERT_NE(a1, nullptr);
  EXPECT_DOUBLE_EQ(a1->last_seen, 95.0);
  EXPECT_FALSE(a1->last_direct.has_value());
  EXPECT_EQ(monitor.Of(*a1, 100.0), Roster::Liveness::kLost);
  // Its own heartbeat later (it was only cut off from actor 0): live again.
  monitor.Observe(Beat("actor", 1, "a1", 100), 101.0);
  EXPECT_EQ(monitor.Of(*monitor.Find("a1"), 101.0), Roster::Liveness::kLive);
  // An older report does not make it older.
  monitor.Observe(Beat("actor", 0, "a0", 100, kRunning, late), 102.0);
  EXPECT_DOUBLE_EQ(monitor.Find("a1")->last_seen, 101.0);
}

TEST(RosterTest, ReportsOfOthersAreNotPassedOnSoADeadPeerAges) {
  // Three processes that each pass on what they heard would refresh a dead peer by every hop's
  // delay; a process lists only the peers it heard itself.
  Roster a("a"), b("b");
  a.Observe(Beat("actor", 9, "dead", 100), 10.0);  // the last heartbeat of the dead one
  b.Observe(Beat("actor", 1, "a", 100, kRunning, a.Late(13.0)), 13.5);
  ASSERT_NE(b.Find("dead"), nullptr);
  EXPECT_DOUBLE_EQ(b.Find("dead")->last_seen, 10.5);
  const std::vector<LatePeer> from_b = b.Late(20.0);
  ASSERT_EQ(from_b.size(), 1u);
  EXPECT_EQ(from_b[0].status.run_id, "a");
  EXPECT_DOUBLE_EQ(a.Late(20.0)[0].age_s, 10.0);
}

TEST(RosterTest, ARestartReplacesTheLostRunOfTheSameRoleAndId) {
  Roster r;
  r.Observe(Beat("actor", 1, "old", 100), 1.0);
  r.Observe(Beat("actor", 1, "new", 200), 1.5);
  // Both live (a duplicate id, or the old one not yet silent): both shown.
  EXPECT_EQ(r.Entries(2.0).size(), 2u);
  r.Observe(Beat("actor", 1, "new", 200), 5.0);
  const std::vector<const Roster::Entry*> e = r.Entries(5.0);
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0]->status.run_id, "new");
  EXPECT_EQ(e[0]->restarts, 1);
  // An earlier run that started later is not replaced by an older one.
  r.Observe(Beat("actor", 2, "x", 300), 5.0);
  r.Observe(Beat("actor", 2, "y", 250), 20.0);
  EXPECT_NE(r.Find("x"), nullptr);
}

TEST(RosterTest, TwoStartingAtOnceAreOrderedTheSameWayByBoth) {
  const PeerStatus a = Beat("solver_learner", 0, "a", 100, kStarting);
  const PeerStatus b = Beat("solver_learner", 0, "b", 100, kStarting);
  const PeerStatus c = Beat("solver_learner", 0, "c", 99, kStarting);
  EXPECT_TRUE(StartsBefore(a, b) != StartsBefore(b, a));
  EXPECT_TRUE(StartsBefore(c, a));
  EXPECT_FALSE(StartsBefore(a, a));
}

TEST(RosterTest, MemoryIsBounded) {
  Roster r("", /*capacity=*/4);
  for (int i = 0; i < 10; ++i) r.Observe(Beat("actor", static_cast<uint32_t>(i), "r" + std::to_string(i), 100), i);
  EXPECT_EQ(r.size(), 4u);
  EXPECT_NE(r.Find("r9"), nullptr);
  EXPECT_EQ(r.Find("r0"), nullptr);
}

TEST(FormatDurationTest, Units) {
  EXPECT_EQ(FormatDuration(59.9), "59s");
  EXPECT_EQ(FormatDuration(723), "12m03s");
  EXPECT_EQ(FormatDuration(3 * 3600 + 125), "3h02m");
  EXPECT_EQ(FormatDuration(2 * 86400 + 3 * 3600), "2d03h");
  EXPECT_EQ(FormatDuration(-1), "-");
}

}  // namespace
}  // namespace ssc::process
