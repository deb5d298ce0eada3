#include "common/process/peer_status.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/base/json.h"

namespace ssc::process {
namespace {

using Json = nlohmann::json;

void AddOptional(JsonObject& o, std::string_view key, const std::optional<double>& v) {
  if (v && std::isfinite(*v)) {
    o.Add(key, *v);
  } else {
    o.AddRaw(key, "null");
  }
}
void AddOptional(JsonObject& o, std::string_view key, const std::optional<int64_t>& v) {
  if (v) {
    o.Add(key, *v);
  } else {
    o.AddRaw(key, "null");
  }
}

std::optional<double> OptDouble(const Json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->get<double>();
}
std::optional<int64_t> OptInt(const Json& j, const char* key) {
  auto it = j.find(key);
  if (it == j.end() || !it->is_number()) return std::nullopt;
  return it->is_number_integer() ? it->get<int64_t>() : static_cast<int64_t>(it->get<double>());
}
std::string Str(const Json& j, const char* key) {
  auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

JsonObject IdentityJson(const PeerStatus& s) {
  JsonObject o;
  o.Add("role", s.role)
      .Add("id", static_cast<int64_t>(s.id))
      .Add("host", s.host)
      .Add("pid", s.pid)
      .Add("run_id", s.run_id)
      .Add("started_ms", s.started_ms)
      .Add("heartbeat_s", s.heartbeat_s)
      .Add("state", s.state)
      .Add("uptime_s", s.uptime_s);
  return o;
}

PeerStatus IdentityOf(const Json& j) {
  PeerStatus s;
  s.role = Str(j, "role");
  s.id = static_cast<uint32_t>(OptInt(j, "id").value_or(0));
  s.host = Str(j, "host");
  s.pid = OptInt(j, "pid").value_or(0);
  s.run_id = Str(j, "run_id");
  s.started_ms = OptInt(j, "started_ms").value_or(0);
  s.heartbeat_s = OptDouble(j, "heartbeat_s").value_or(1.0);
  s.state = Str(j, "state");
  s.uptime_s = OptDouble(j, "uptime_s").value_or(0.0);
  return s;
}

bool Sane(double heartbeat_s) { return std::isfinite(heartbeat_s) && heartbeat_s > 0.0 && heartbeat_s < 3600.0; }

}  // namespace

Vitals& Vitals::Headline(std::string name, double v) {
  headline.emplace_back(std::move(name), JsonNumber(v));
  return *this;
}

Vitals& Vitals::Headline(std::string name, const std::vector<std::optional<double>>& v) {
  std::string text = "[";
  for (size_t i = 0; i < v.size(); ++i) {
    if (i > 0) text += ',';
    text += v[i] ? JsonNumber(*v[i]) : std::string("null");
  }
  text += ']';
  headline.emplace_back(std::move(name), std::move(text));
  return *this;
}

void Vitals::Merge(const Vitals& next) {
  const std::vector<std::pair<std::string, std::string>> kept = std::move(headline);
  *this = next;
  for (const auto& [name, value] : kept) {
    const bool renewed = std::any_of(next.headline.begin(), next.headline.end(),
                                     [&](const auto& h) { return h.first == name; });
    if (!renewed) headline.emplace_back(name, value);
  }
}

std::string StatusJson(const LocalStatus& s) {
  JsonObject o;
  o.Add("experiment", s.experiment)
      .Add("run_id", s.run_id)
      .Add("started_ms", s.started_ms)
      .Add("heartbeat_s", s.heartbeat_s)
      .Add("state", s.state)
      .Add("waiting_for", s.waiting_for);
  AddOptional(o, "fps", s.vitals.frames_per_s);
  AddOptional(o, "version", s.vitals.version);
  AddOptional(o, "lag", s.vitals.lag);
  AddOptional(o, "queue", s.vitals.queue);
  JsonObject rejected;
  int64_t total = 0;
  std::map<std::string, int64_t> all(s.vitals.rejected.begin(), s.vitals.rejected.end());
  for (const auto& [reason, n] : s.dds_rejected) all[reason] += static_cast<int64_t>(n);
  for (const auto& [reason, n] : all) {
    rejected.Add(reason, n);
    total += n;
  }
  o.Add("rejected", rejected).Add("rejected_total", total);
  JsonObject headline;
  for (const auto& [name, value] : s.vitals.headline) headline.AddRaw(name, value);
  o.Add("headline", headline);
  AddOptional(o, "last_error_age_s", s.last_error_age_s);
  if (!s.detail_json.empty()) o.AddRaw("detail", s.detail_json);
  std::string late = "[";
  for (size_t i = 0; i < s.late.size(); ++i) {
    if (i > 0) late += ',';
    JsonObject e = IdentityJson(s.late[i].status);
    e.Add("age_s", s.late[i].age_s);
    late += e.Str();
  }
  late += ']';
  o.AddRaw("late", late);
  return o.Str();
}

Result<PeerStatus> ParseStatus(const StatusFields& f) {
  const Json j = Json::parse(f.counters_json, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded() || !j.is_object()) return InvalidArgument("status counters are not a JSON object");
  PeerStatus s;
  s.run_id = Str(j, "run_id");
  if (s.run_id.empty()) return InvalidArgument("status without a run_id");
  s.role = f.role;
  s.id = f.id;
  s.host = f.host;
  s.pid = f.pid;
  s.uptime_s = f.uptime_s;
  s.last_error = f.last_error;
  s.experiment = Str(j, "experiment");
  s.started_ms = OptInt(j, "started_ms").value_or(0);
  s.heartbeat_s = OptDouble(j, "heartbeat_s").value_or(1.0);
  if (!Sane(s.heartbeat_s)) s.heartbeat_s = 1.0;
  s.state = Str(j, "state");
  s.waiting_for = Str(j, "waiting_for");
  s.frames_per_s = OptDouble(j, "fps");
  s.lag = OptDouble(j, "lag");
  s.last_error_age_s = OptDouble(j, "last_error_age_s");
  s.version = OptInt(j, "version");
  s.queue = OptInt(j, "queue");
  if (auto it = j.find("rejected"); it != j.end() && it->is_object()) {
    for (const auto& [reason, n] : it->items())
      if (n.is_number()) s.rejected[reason] = n.get<int64_t>();
  }
  s.rejected_total = OptInt(j, "rejected_total").value_or(0);
  if (auto it = j.find("headline"); it != j.end() && it->is_object()) s.headline_json = it->dump();
  if (auto it = j.find("late"); it != j.end() && it->is_array()) {
    for (const Json& e : *it) {
      if (!e.is_object()) continue;
      LatePeer p{IdentityOf(e), OptDouble(e, "age_s").value_or(0.0)};
      if (p.status.run_id.empty() || !std::isfinite(p.age_s) || p.age_s < 0 || !Sane(p.status.heartbeat_s)) continue;
      p.status.experiment = s.experiment;
      s.late.push_back(std::move(p));
    }
  }
  return s;
}

bool StartsBefore(const PeerStatus& a, const PeerStatus& b) {
  return std::tie(a.started_ms, a.host, a.pid, a.run_id) < std::tie(b.started_ms, b.host, b.pid, b.run_id);
}

// ---------------------------------------------------------------------------------------------

void Roster::Observe(const PeerStatus& s, double now) {
  if (s.run_id == self_) return;
  if (s.state == kRefused) {
    // A second learner that never ran: not a process of the experiment.
    Forget(s.run_id);
    return;
  }
  Upsert(s, now, /*direct=*/true);
  for (const LatePeer& p : s.late) {
    if (p.status.run_id == self_) continue;
    Upsert(p.status, now - p.age_s, /*direct=*/false);
  }
  Prune(now);
}

void Roster::Upsert(const PeerStatus& s, double seen, bool direct) {
  if (std::find(forgotten_.begin(), forgotten_.end(), s.run_id) != forgotten_.end()) return;
  auto it = entries_.find(s.run_id);
  if (it == entries_.end()) {
    Entry e;
    e.status = s;
    e.status.late.clear();
    e.last_seen = seen;
    if (direct) e.last_direct = seen;
    entries_.emplace(s.run_id, std::move(e));
    return;
  }
  Entry& e = it->second;
  if (direct) {
    // A direct heartbeat carries everything; a report of a late peer only its identity.
    e.status = s;
    e.status.late.clear();
    e.last_direct = std::max(e.last_direct.value_or(seen), seen);
    e.last_seen = std::max(e.last_seen, seen);
  } else if (seen > e.last_seen) {
    e.last_seen = seen;
    e.status.state = s.state;
    e.status.uptime_s = std::max(e.status.uptime_s, s.uptime_s);
  }
}

Roster::Liveness Roster::Of(const Entry& e, double now) const {
  if (e.status.state == kStopped) return Liveness::kStopped;
  return now - e.last_seen <= kLostAfterBeats * e.status.heartbeat_s ? Liveness::kLive : Liveness::kLost;
}

void Roster::Forget(const std::string& run_id) {
  entries_.erase(run_id);
  forgotten_.push_back(run_id);
  while (forgotten_.size() > 4 * capacity_) forgotten_.pop_front();
}

void Roster::Prune(double now) {
  // A run that is no longer live, with a later run of the same role and id: the later one
  // replaced it (a restart); it shows as that run's restart count.
  std::vector<std::string> fold;
  for (auto& [run, e] : entries_) {
    if (Of(e, now) == Liveness::kLive) continue;
    for (auto& [other_run, other] : entries_) {
      if (other_run == run || other.status.role != e.status.role || other.status.id != e.status.id) continue;
      if (StartsBefore(e.status, other.status)) {
        other.restarts = std::max(other.restarts, e.restarts + 1);
        fold.push_back(run);
        break;
      }
    }
  }
  for (const std::string& run : fold) Forget(run);
  // Bounded memory: past capacity the entry heard of longest ago goes.
  while (entries_.size() > capacity_) {
    auto oldest = std::min_element(entries_.begin(), entries_.end(),
                                   [](const auto& a, const auto& b) { return a.second.last_seen < b.second.last_seen; });
    Forget(oldest->first);
  }
}

std::vector<const Roster::Entry*> Roster::Entries(double now) {
  Prune(now);
  std::vector<const Entry*> out;
  out.reserve(entries_.size());
  for (const auto& [run, e] : entries_) out.push_back(&e);
  // Learners first, then by role, id, start.
  const auto rank = [](const std::string& role) {
    return role == "solver_learner" ? 0 : role == "setter_learner" ? 1 : 2;
  };
  std::sort(out.begin(), out.end(), [&](const Entry* a, const Entry* b) {
    return std::make_tuple(rank(a->status.role), std::cref(a->status.role), a->status.id, a->status.started_ms,
                           std::cref(a->status.run_id)) <
           std::make_tuple(rank(b->status.role), std::cref(b->status.role), b->status.id, b->status.started_ms,
                           std::cref(b->status.run_id));
  });
  return out;
}

std::vector<LatePeer> Roster::Late(double now) {
  Prune(now);
  std::vector<LatePeer> out;
  for (const auto& [run, e] : entries_) {
    // Only what this process heard itself: a report passed on again would come back younger by
    // each hop's delivery delay, and processes that pass it round in a cycle would keep a dead
    // one looking alive.
    if (!e.last_direct) continue;
    const double age = now - *e.last_direct;
    if (e.status.state == kStopped || age >= kLateAfterBeats * e.status.heartbeat_s) out.push_back({e.status, age});
  }
  std::sort(out.begin(), out.end(), [](const LatePeer& a, const LatePeer& b) { return a.age_s < b.age_s; });
  if (out.size() > kMaxLatePeers) out.resize(kMaxLatePeers);
  for (LatePeer& p : out) {
    p.status.late.clear();
    p.status.rejected.clear();
  }
  return out;
}

const Roster::Entry* Roster::Find(const std::string& run_id) const {
  auto it = entries_.find(run_id);
  return it == entries_.end() ? nullptr : &it->second;
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "-";
  const int64_t s = static_cast<int64_t>(seconds);
  if (s < 60) return fmt::format("{}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", s / 60, s % 60);
  if (s < 86400) return fmt::format("{}h{:02d}m", s / 3600, (s % 3600) / 60);
  return fmt::format("{}d{:02d}h", s / 86400, (s % 86400) / 3600);
}

}  // namespace ssc::process
