// The monitor's table (ssc_monitor): one line per process of an experiment from the roster of
// heartbeats (common/process/peer_status.h), fixed columns for scripts, or one JSON object.
//
//   experiment remedy partition ssc.remedy domain 0 at 12:03:04 UTC: 4 processes, 3 live, 1 lost, 0 stopped
//   ROLE            ID  HOST   PID    UPTIME  STATE    SEEN  FPS   VERSION  LAG  QUEUE  REJECTED  LAST_ERROR
//   solver_learner  0   node1  12345  1h02m   running  0.4s  7712  1200     1.4  3      0         -
//   actor           1   node2  2223   3m10s   lost     12s   -     -        -    -      0         -
//   (blank line)
//   headline solver_learner: eval_success=0.81
//   rejected setter_learner: unusable_episode=2
//
// Every column but LAST_ERROR is one token ("-" when there is no value), so a line splits on
// whitespace into 12 fields and the rest is the last error ("<age> ago: <message>" or "-").
// STATE is the process's own (starting, running, waiting:<what>, stopping) while it is live,
// else lost or stopped; SEEN is the time since its last heartbeat.
#pragma once

#include <string>
#include <vector>

#include "common/process/peer_status.h"

namespace ssc::monitor {

struct TableInfo {
  std::string experiment;
  std::string partition;
  int domain = 0;
  double wall_now = 0.0;  // unix seconds, for the header's clock
};

// One process as the table shows it, at monotonic time `now`.
struct Row {
  process::PeerStatus status;
  std::string state;    // running, waiting:solver_parameters, lost, stopped...
  double seen_s = 0.0;  // since the last heartbeat (or a peer's report of it)
  int restarts = 0;
  bool live = false;
};
std::vector<Row> RowsOf(process::Roster& roster, double now);

std::string FormatTable(const std::vector<Row>& rows, const TableInfo& info);
std::string TableJson(const std::vector<Row>& rows, const TableInfo& info);

}  // namespace ssc::monitor
