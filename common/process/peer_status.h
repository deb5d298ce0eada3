// The status heartbeat (topic ssc_status) as every process sends it and the monitor
// (deploy/tools/ssc_monitor) and the single-learner check read it. No DDS here: the runtime
// (process.cc) and the monitor move the fields in and out of dds::StatusMessage.
//
//   Vitals        what a role reports of itself at each report: frames/s, parameter version,
//                 lag, queue, rejects of its own, headline figures
//   LocalStatus   this process's whole heartbeat -> StatusJson() -> Status.counters_json
//   PeerStatus    one received heartbeat, parsed (ParseStatus)
//   Roster        every process heard of, live or not: from direct heartbeats and from the late
//                 peers other processes list in theirs, so a monitor started after a process
//                 died still shows it as lost. Time is a number the caller passes (monotonic
//                 seconds), so a unit test drives it with a fake clock.
//
// counters_json (one JSON object; absent figures are null):
//   {"experiment":"x", "run_id":"<16 hex>", "started_ms":<unix ms>, "heartbeat_s":1,
//    "state":"running", "waiting_for":"", "fps":7712.3, "version":1200, "lag":1.4, "queue":3,
//    "rejected":{"old_sequence":3}, "rejected_total":3, "headline":{"eval_success":0.81},
//    "last_error_age_s":12.5, "detail":{...}, "late":[{"role":..,"id":..,"host":..,"pid":..,
//    "run_id":..,"started_ms":..,"heartbeat_s":..,"state":..,"uptime_s":..,"age_s":..}, ...]}
// The IDL fields carry role, id, host, pid, uptime_s and last_error (the last warning logged).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/status.h"

namespace ssc::process {

// A process is lost when no heartbeat of it arrived for this many of its heartbeat periods.
inline constexpr double kLostAfterBeats = 3.0;
// A heartbeat lists the peers its sender has not heard from directly for this many periods (the
// monitor's view of a process that died before the monitor started). Above 1 + the jitter of
// one drain per period, so a live peer is seldom listed.
inline constexpr double kLateAfterBeats = 2.0;
// How many late peers one heartbeat lists at most (the most recently heard first).
inline constexpr size_t kMaxLatePeers = 32;

// Process states: starting (a learner checking that no other of its role runs), running,
// waiting (for a peer: see waiting_for), stopping (shutdown requested), stopped (clean exit),
// refused (a second learner of a role; it exits).
inline constexpr std::string_view kStarting = "starting", kRunning = "running", kWaiting = "waiting",
                                  kStopping = "stopping", kStopped = "stopped", kRefused = "refused";

// (Every member has an initializer, so a designated initializer may name only some.)
struct Vitals {
  std::optional<double> frames_per_s = std::nullopt;  // env frames acted (actor) or consumed (learners) per second
  std::optional<int64_t> version = std::nullopt;      // parameters published (learners) or acted with (actors)
  std::optional<double> lag = std::nullopt;           // mean lag of the consumed samples, in versions
  std::optional<int64_t> queue = std::nullopt;        // samples received and waiting to be trained on
  // Samples the role dropped itself (beyond the DDS validators' counts), by reason.
  std::map<std::string, int64_t> rejected = {};
  // Headline figures by name, each a JSON value (JsonNumber(x), an array). A report without a
  // value for one leaves it out and the previous value stays (Merge).
  std::vector<std::pair<std::string, std::string>> headline = {};

  Vitals& Headline(std::string name, double v);
  Vitals& Headline(std::string name, const std::vector<std::optional<double>>& v);
  // Replaces every figure by `next`'s, except headline figures `next` does not have.
  void Merge(const Vitals& next);
};

struct LatePeer;

struct LocalStatus {
  std::string experiment;
  std::string run_id;  // 16 hex digits
  int64_t started_ms = 0;
  double heartbeat_s = 1.0;
  std::string state = std::string(kStarting);
  std::string waiting_for;
  Vitals vitals;
  std::map<std::string, uint64_t> dds_rejected;  // the DDS validators' counts (RejectCounters)
  std::optional<double> last_error_age_s;
  std::string detail_json;  // an object, or empty
  std::vector<LatePeer> late;
};
std::string StatusJson(const LocalStatus& s);

// The fields of one dds::StatusMessage.
struct StatusFields {
  std::string role;
  uint32_t id = 0;
  std::string host;
  int64_t pid = 0;
  double uptime_s = 0.0;
  std::string counters_json;
  std::string last_error;
};

struct PeerStatus {
  std::string role;
  uint32_t id = 0;
  std::string host;
  int64_t pid = 0;
  double uptime_s = 0.0;
  std::string last_error;
  std::string experiment;
  std::string run_id;
  int64_t started_ms = 0;
  double heartbeat_s = 1.0;
  std::string state;
  std::string waiting_for;
  std::optional<double> frames_per_s, lag, last_error_age_s;
  std::optional<int64_t> version, queue;
  std::map<std::string, int64_t> rejected;
  int64_t rejected_total = 0;
  std::string headline_json = "{}";  // a JSON object
  std::vector<LatePeer> late;        // the sender's late peers
};

// A peer a process has not heard for a while, as its heartbeat lists it.
struct LatePeer {
  PeerStatus status;   // identity, state and uptime only
  double age_s = 0.0;  // seconds since the sender last heard it
};

// An error when counters_json is not an object with a run_id (a heartbeat of another program).
Result<PeerStatus> ParseStatus(const StatusFields& f);

// The order two learners of a role starting at once are ranked in: the one that started first
// (then by host, pid, run id) runs; every process computes the same order.
bool StartsBefore(const PeerStatus& a, const PeerStatus& b);

class Roster {
 public:
  enum class Liveness { kLive, kLost, kStopped };
  struct Entry {
    PeerStatus status;
    double last_seen = 0.0;                // newest evidence: a heartbeat, or a peer's report
    std::optional<double> last_direct;     // newest heartbeat heard from it directly
    int restarts = 0;                      // earlier runs of this role and id it replaced
  };

  // Heartbeats of `self_run_id` (this process's own, read back) are ignored.
  explicit Roster(std::string self_run_id = "", size_t capacity = 256)
      : self_(std::move(self_run_id)), capacity_(capacity) {}

  // A heartbeat heard at `now`, with the late peers it lists.
  void Observe(const PeerStatus& s, double now);
  Liveness Of(const Entry& e, double now) const;
  // Entries in a stable order (role, id, start). Runs replaced by a later run of the same role
  // and id are folded into it (restarts) once they are not live.
  std::vector<const Entry*> Entries(double now);
  // Peers not heard directly for kLateAfterBeats of their periods, or stopped (what this
  // process's heartbeat lists), the most recently heard first, at most kMaxLatePeers. Peers known
  // only from others' reports are not passed on.
  std::vector<LatePeer> Late(double now);
  const Entry* Find(const std::string& run_id) const;
  size_t size() const { return entries_.size(); }

 private:
  void Upsert(const PeerStatus& s, double seen, bool direct);
  void Prune(double now);
  void Forget(const std::string& run_id);

  std::string self_;
  size_t capacity_;
  std::map<std::string, Entry> entries_;  // run id -> entry
  std::deque<std::string> forgotten_;     // run ids folded or refused: later reports of them are ignored
};

// "59s", "12m03s", "3h02m", "2d03h".
std::string FormatDuration(double seconds);

}  // namespace ssc::process
