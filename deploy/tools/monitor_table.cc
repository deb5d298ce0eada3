#include "deploy/tools/monitor_table.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <optional>
#include <string_view>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/base/json.h"

namespace ssc::monitor {
namespace {

using process::PeerStatus;
using process::Roster;

std::string Token(std::string s) {
  if (s.empty()) return "-";
  for (char& c : s)
    if (c == ' ' || c == '\t' || c == '\n') c = '_';
  return s;
}

std::string Seen(double s) { return s < 10.0 ? fmt::format("{:.1f}s", std::max(0.0, s)) : process::FormatDuration(s); }

std::string OrDash(const std::optional<double>& v, const char* format) {
  return v && std::isfinite(*v) ? fmt::format(fmt::runtime(format), *v) : std::string("-");
}
std::string OrDash(const std::optional<int64_t>& v) { return v ? std::to_string(*v) : std::string("-"); }

std::string LastError(const Row& r) {
  if (r.status.last_error.empty()) return "-";
  std::string msg = r.status.last_error;
  std::replace(msg.begin(), msg.end(), '\n', ' ');
  const std::optional<double>& age = r.status.last_error_age_s;
  return age ? fmt::format("{} ago: {}", Seen(*age + r.seen_s), msg) : msg;
}

// "eval_success=0.81", "calibration=0.14/-/0.71/0.92" for the headline line.
std::string HeadlineText(const std::string& headline_json) {
  const nlohmann::json j = nlohmann::json::parse(headline_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return "";
  const auto num = [](const nlohmann::json& v) {
    return v.is_number() ? fmt::format("{:.3g}", v.get<double>()) : std::string("-");
  };
  std::string out;
  for (const auto& [name, v] : j.items()) {
    std::string text;
    if (v.is_array()) {
      for (const auto& x : v) text += (text.empty() ? "" : "/") + num(x);
    } else {
      text = num(v);
    }
    out += fmt::format(" {}={}", name, text);
  }
  return out;
}

std::string Header(const std::vector<Row>& rows, const TableInfo& info) {
  int live = 0, lost = 0, stopped = 0;
  for (const Row& r : rows) {
    live += r.live ? 1 : 0;
    lost += r.state == "lost" ? 1 : 0;
    stopped += r.state == process::kStopped ? 1 : 0;
  }
  const std::time_t t = static_cast<std::time_t>(info.wall_now);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char clock[16];
  std::strftime(clock, sizeof clock, "%H:%M:%S", &tm);
  return fmt::format("experiment {} partition {} domain {} at {} UTC: {} processes, {} live, {} lost, {} stopped",
                     info.experiment, info.partition, info.domain, clock, rows.size(), live, lost, stopped);
}

}  // namespace

std::vector<Row> RowsOf(Roster& roster, double now) {
  std::vector<Row> rows;
  for (const Roster::Entry* e : roster.Entries(now)) {
    Row r;
    r.status = e->status;
    r.seen_s = now - e->last_seen;
    r.restarts = e->restarts;
    const Roster::Liveness l = roster.Of(*e, now);
    r.live = l == Roster::Liveness::kLive;
    if (l == Roster::Liveness::kLost) {
      r.state = "lost";
    } else if (l == Roster::Liveness::kStopped) {
      r.state = std::string(process::kStopped);
    } else {
      r.state = Token(e->status.state.empty() ? std::string("?") : e->status.state);
      if (e->status.state == process::kWaiting && !e->status.waiting_for.empty())
        r.state += ":" + Token(e->status.waiting_for);
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string FormatTable(const std::vector<Row>& rows, const TableInfo& info) {
  static const std::vector<std::string> kHeads = {"ROLE", "ID",  "HOST",    "PID", "UPTIME", "STATE",   "SEEN",
                                                  "FPS",  "VERSION", "LAG", "QUEUE",  "REJECTED", "LAST_ERROR"};
  std::vector<std::vector<std::string>> cells;
  for (const Row& r : rows) {
    const PeerStatus& s = r.status;
    cells.push_back({Token(s.role), std::to_string(s.id), Token(s.host), std::to_string(s.pid),
                     process::FormatDuration(s.uptime_s), r.state, Seen(r.seen_s),
                     r.live ? OrDash(s.frames_per_s, "{:.0f}") : "-", OrDash(s.version),
                     r.live ? OrDash(s.lag, "{:.1f}") : "-", r.live ? OrDash(s.queue) : "-",
                     std::to_string(s.rejected_total), LastError(r)});
  }
  std::vector<size_t> width(kHeads.size());
  for (size_t c = 0; c < kHeads.size(); ++c) {
    width[c] = kHeads[c].size();
    for (const auto& row : cells) width[c] = std::max(width[c], row[c].size());
  }
  const auto line = [&](const std::vector<std::string>& v) {
    std::string out;
    for (size_t c = 0; c < v.size(); ++c) {
      out += v[c];
      if (c + 1 < v.size()) out += std::string(width[c] - v[c].size() + 2, ' ');
    }
    return out + "\n";
  };
  std::string out = Header(rows, info) + "\n" + line(kHeads);
  for (const auto& row : cells) out += line(row);
  std::string footer;
  for (const Row& r : rows) {
    if (r.status.role.find("learner") == std::string::npos) continue;
    const std::string h = HeadlineText(r.status.headline_json);
    if (!h.empty()) footer += fmt::format("headline {}:{}\n", r.status.role, h);
  }
  for (const Row& r : rows) {
    std::string reasons;
    for (const auto& [reason, n] : r.status.rejected)
      if (n > 0) reasons += fmt::format(" {}={}", reason, n);
    if (!reasons.empty()) footer += fmt::format("rejected {} {}:{}\n", r.status.role, r.status.id, reasons);
  }
  if (!footer.empty()) out += "\n" + footer;
  return out;
}

std::string TableJson(const std::vector<Row>& rows, const TableInfo& info) {
  std::string procs = "[";
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const PeerStatus& s = r.status;
    JsonObject o;
    o.Add("role", s.role)
        .Add("id", static_cast<int64_t>(s.id))
        .Add("host", s.host)
        .Add("pid", s.pid)
        .Add("run_id", s.run_id)
        .Add("uptime_s", s.uptime_s)
        .Add("state", r.state)
        .Add("live", r.live)
        .Add("seen_s", r.seen_s)
        .Add("restarts", static_cast<int64_t>(r.restarts));
    const auto opt = [&](std::string_view key, const auto& v) {
      if (v) {
        o.Add(key, *v);
      } else {
        o.AddRaw(key, "null");
      }
    };
    opt("fps", s.frames_per_s);
    opt("version", s.version);
    opt("lag", s.lag);
    opt("queue", s.queue);
    JsonObject rejected;
    for (const auto& [reason, n] : s.rejected) rejected.Add(reason, n);
    o.Add("rejected", rejected).Add("rejected_total", s.rejected_total);
    o.AddRaw("headline", s.headline_json.empty() ? "{}" : s.headline_json);
    o.Add("last_error", s.last_error);
    opt("last_error_age_s", s.last_error_age_s);
    if (i > 0) procs += ',';
    procs += o.Str();
  }
  procs += ']';
  JsonObject out;
  out.Add("experiment", info.experiment)
      .Add("partition", info.partition)
      .Add("domain", static_cast<int64_t>(info.domain))
      .Add("t", info.wall_now)
      .AddRaw("processes", procs);
  return out.Str();
}

}  // namespace ssc::monitor
