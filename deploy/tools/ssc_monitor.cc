// ssc_monitor: every process of an experiment, live, from its status heartbeats (topic
// ssc_status, common/process/peer_status.h), on any host that reaches the experiment's DDS
// domain. Joins the experiment's partition (experiment.name) and domain (transport.*) of the
// config; publishes nothing, so it never shows in its own table.
//
//   ssc_monitor --config CFG [--set experiment.name=X]           redraws every second (ANSI)
//   ssc_monitor --config CFG --once [--json] [--wait-s S]         listens S s (default 3
//                                                                 heartbeat periods), prints once
// A process not heard for 3 of its heartbeat periods stays in the table as lost, with the time
// since its last heartbeat; processes the others report as late (their heartbeats list them)
// show too, so a monitor started after a process died still shows it.
#include <cstdio>
#include <string>
#include <vector>

#include "common/base/flags.h"
#include "common/base/run_dir.h"
#include "common/base/shutdown.h"
#include "common/dds/dds.h"
#include "common/process/peer_status.h"
#include "deploy/tools/monitor_table.h"

namespace ssc::monitor {
namespace {

Result<double> ParseSeconds(const Flags& f, const std::string& name) {
  const std::string& v = f.Get(name);
  char* end = nullptr;
  const double x = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !(x >= 0.0)) return InvalidArgument("--" + name + ": not a number of seconds: '" + v + "'");
  return x;
}

Status Run(int argc, char** argv) {
  Flags flags("ssc_monitor", "a live table of every process of an experiment, from its status heartbeats");
  flags.Switch("once", "listen --wait-s seconds, print the table once to stdout and exit")
      .Switch("json", "with --once: one JSON object instead of the table")
      .Value("wait-s", "", "with --once: how long to listen (default: 3 status.heartbeat_s periods)")
      .Value("interval-s", "1", "live mode: seconds between redraws");
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  SSC_ASSIGN_OR_RETURN(Config cfg, flags.LoadConfig());
  const bool once = flags.Has("once");
  const double heartbeat_s = cfg.Float("status.heartbeat_s");
  double wait_s = 3.0 * heartbeat_s;
  if (!flags.Get("wait-s").empty()) {
    SSC_ASSIGN_OR_RETURN(wait_s, ParseSeconds(flags, "wait-s"));
  }
  SSC_ASSIGN_OR_RETURN(double interval_s, ParseSeconds(flags, "interval-s"));
  interval_s = std::max(0.1, interval_s);

  Shutdown::Install();
  SSC_ASSIGN_OR_RETURN(auto node, dds::Node::Create(cfg, "monitor", 0));
  SSC_ASSIGN_OR_RETURN(auto reader, node->StatusReader());
  const TableInfo base{.experiment = cfg.Str("experiment.name"),
                       .partition = node->transport().partition,
                       .domain = node->transport().domain_id};
  process::Roster roster;
  std::vector<dds::Loaned<dds::StatusMessage>> got;
  const double start = MonotonicSeconds();
  double next_draw = once ? start + wait_s : start;
  while (true) {
    const double now = MonotonicSeconds();
    if (now >= next_draw) {
      TableInfo info = base;
      info.wall_now = WallSeconds();
      const std::vector<Row> rows = RowsOf(roster, now);
      if (once) {
        std::printf("%s", flags.Has("json") ? (TableJson(rows, info) + "\n").c_str() : FormatTable(rows, info).c_str());
        std::fflush(stdout);
        return Status::Ok();
      }
      // Home, clear, then the table: one redraw in place.
      std::printf("\033[H\033[2J%s", FormatTable(rows, info).c_str());
      std::fflush(stdout);
      next_draw = now + interval_s;
    }
    got.clear();
    Result<int> n = reader.Take(got, 256, std::max(0.0, next_draw - MonotonicSeconds()));
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kCancelled) return Status::Ok();  // Ctrl-C
      return n.status();
    }
    const double at = MonotonicSeconds();
    for (const auto& m : got) {
      const dds::StatusMessage& s = m.get();
      Result<process::PeerStatus> p =
          process::ParseStatus({s.role, s.id, s.host, s.pid, s.uptime_s, s.counters_json, s.last_error});
      if (p.ok() && p->experiment == base.experiment) roster.Observe(*p, at);
    }
  }
}

}  // namespace
}  // namespace ssc::monitor

int main(int argc, char** argv) { return ssc::ExitWithError("ssc_monitor", ssc::monitor::Run(argc, argv)); }
