// dds_probe: checks a network (or a machine) for the DDS layer before a run, and drives the
// integration tests and the transport benchmark. Every mode prints one JSON line on stdout.
//
//   dds_probe pub --config X [--size-steps 100 --height 72 --width 96 --rate 0 --seconds 10 --actor-id N --hold-s 0]
//   dds_probe sub --config X [--seconds 10 --expect N --verify]
//   dds_probe episode-pub / episode-sub     the same for EpisodeResult
//             [--env-shape] shapes, goal box and step limit of the config's env (else the flags)
//             [--corrupt none,bad_length,...]  episode-pub: sample k is corrupted by the k-th
//             kind of the list (cyclically), so a receiver's reject counters can be checked
//   dds_probe params-pub [--versions K --blob-size N --layout-hash H --linger-s S]
//   dds_probe params-sub [--expect-version V --settle-s 1]   late joiner: newest snapshot only
//   dds_probe status --peers N              heartbeat until N processes are seen
//   dds_probe xml                           the generated Cyclone DDS XML
#include <unistd.h>

#include <algorithm>
#include <limits>
#include <string_view>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "common/base/flags.h"
#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/run_dir.h"
#include "common/base/shutdown.h"
#include "common/dds/dds.h"
#include "env/env_spec.h"
#include "deploy/tools/synthetic.h"

namespace ssc::dds {
namespace {

struct Args {
  const Flags& f;
  Result<int64_t> Int(const std::string& name) const {
    auto v = ParseInt(f.Get(name));
    if (!v.ok()) return InvalidArgument("--" + name + " '" + f.Get(name) + "' is not an integer");
    return v;
  }
  Result<double> Float(const std::string& name) const {
    auto v = ParseFloat(f.Get(name));
    if (!v.ok()) return InvalidArgument("--" + name + " '" + f.Get(name) + "' is not a number");
    return v;
  }
};

void PrintJson(const JsonObject& o) {
  std::fputs((o.Str() + "\n").c_str(), stdout);
  std::fflush(stdout);
}

Result<TrajectoryShape> ShapeFromFlags(const Args& a) {
  TrajectoryShape s;
  SSC_ASSIGN_OR_RETURN(int64_t T, a.Int("size-steps"));
  SSC_ASSIGN_OR_RETURN(int64_t H, a.Int("height"));
  SSC_ASSIGN_OR_RETURN(int64_t W, a.Int("width"));
  SSC_ASSIGN_OR_RETURN(int64_t C, a.Int("channels"));
  SSC_ASSIGN_OR_RETURN(int64_t A, a.Int("actions"));
  SSC_ASSIGN_OR_RETURN(int64_t G, a.Int("goal-dim"));
  SSC_ASSIGN_OR_RETURN(int64_t S, a.Int("state-size"));
  for (auto [name, v] : {std::pair{"size-steps", T}, {"height", H}, {"width", W}, {"channels", C},
                         {"actions", A}, {"goal-dim", G}, {"state-size", S}}) {
    if (v < 0 || v > 65535) return InvalidArgument(std::string("--") + name + " must be in 0..65535");
  }
  s.unroll_length = int(T), s.height = int(H), s.width = int(W), s.channels = int(C);
  s.num_actions = int(A), s.goal_dim = int(G), s.state_size = int(S);
  return s;
}

Result<EpisodeShape> EpisodeShapeFromFlags(const Args& a, const Config& cfg) {
  EpisodeShape s;
  if (a.f.Has("env-shape")) {
    SSC_ASSIGN_OR_RETURN(const env::EnvSpec spec, env::SpecOf(cfg.Str("env.name"), cfg.Map("env.params")));
    return EpisodeShape{.height = spec.height, .width = spec.width, .channels = spec.channels,
                        .cond_size = env::kConditioningSize, .goal_dim = spec.goal.dim,
                        .goal_box = {spec.goal.low, spec.goal.high}, .max_episode_length = spec.max_steps};
  }
  SSC_ASSIGN_OR_RETURN(int64_t H, a.Int("height"));
  SSC_ASSIGN_OR_RETURN(int64_t W, a.Int("width"));
  SSC_ASSIGN_OR_RETURN(int64_t C, a.Int("channels"));
  SSC_ASSIGN_OR_RETURN(int64_t G, a.Int("goal-dim"));
  SSC_ASSIGN_OR_RETURN(int64_t K, a.Int("cond-size"));
  s.height = int(H), s.width = int(W), s.channels = int(C), s.goal_dim = int(G), s.cond_size = int(K);
  return s;
}

// Waits until `want` readers matched the writer (discovery done) or the wait expires.
template <class W>
Status WaitForReaders(W& writer, int want, double wait_s) {
  const double end = MonotonicSeconds() + wait_s;
  while (writer.MatchedReaders() < want) {
    if (MonotonicSeconds() > end) {
      return Unavailable("no reader matched on '" + writer.topic() + "' within " + std::to_string(wait_s) +
                         " s (same experiment.name, domain and interface?)");
    }
    if (Shutdown::SleepFor(0.01)) return Cancelled("shutdown");
  }
  return Status::Ok();
}

// Shared publish loop: `send(seq)` writes the message for sequence number seq.
template <class Msg, class Send>
Status PublishLoop(const Args& a, TopicWriter<Msg>& writer, Send send, size_t payload_bytes, const char* mode,
                   uint32_t actor_id) {
  SSC_ASSIGN_OR_RETURN(double rate, a.Float("rate"));
  SSC_ASSIGN_OR_RETURN(double seconds, a.Float("seconds"));
  SSC_ASSIGN_OR_RETURN(int64_t count, a.Int("count"));
  SSC_ASSIGN_OR_RETURN(int64_t readers, a.Int("readers"));
  SSC_ASSIGN_OR_RETURN(double wait_s, a.Float("wait-s"));
  SSC_RETURN_IF_ERROR(WaitForReaders(writer, int(readers), wait_s));
  const double start = MonotonicSeconds();
  uint64_t sent = 0;
  for (uint64_t seq = 0;; ++seq) {
    const double now = MonotonicSeconds();
    if (Shutdown::Requested() || (count > 0 && int64_t(seq) >= count) || (count == 0 && now - start >= seconds)) break;
    if (rate > 0) {
      const double due = start + double(seq) / rate;
      if (due > now && Shutdown::SleepFor(due - now)) break;
    }
    Status s = send(seq);
    if (s.ok()) {
      ++sent;
    } else if (s.code() != StatusCode::kUnavailable || writer.drops() == 0) {
      return s;
    }
  }
  const double elapsed = std::max(1e-9, MonotonicSeconds() - start);
  Status acks = writer.WaitForAcks(10);
  // An acknowledgement means the reader's participant received the sample, not that it is in
  // the reader's queue: a sample still waiting for room in a full reader is dropped when its
  // writer is deleted. --hold-s keeps the writer until a slow reader has taken it in.
  SSC_ASSIGN_OR_RETURN(double hold_s, a.Float("hold-s"));
  if (hold_s > 0) Shutdown::SleepFor(hold_s);
  JsonObject o;
  o.Add("mode", mode).Add("actor_id", int64_t(actor_id)).Add("sent", sent).Add("drops", writer.drops());
  o.Add("payload_bytes", uint64_t(payload_bytes)).Add("seconds", elapsed);
  o.Add("samples_per_s", double(sent) / elapsed).Add("bytes_per_s", double(sent * payload_bytes) / elapsed);
  o.Add("acked", acks.ok());
  PrintJson(o);
  return Status::Ok();
}

// Shared receive loop: `check(msg)` returns "" or the name of a mismatching field.
template <class Msg, class Check, class Bytes>
Status SubscribeLoop(const Args& a, Node& node, TopicReader<Msg>& reader, Check check, Bytes bytes_of,
                     const char* mode) {
  SSC_ASSIGN_OR_RETURN(double seconds, a.Float("seconds"));
  SSC_ASSIGN_OR_RETURN(int64_t expect, a.Int("expect"));
  SSC_ASSIGN_OR_RETURN(double idle_s, a.Float("idle-s"));
  SSC_ASSIGN_OR_RETURN(int64_t take_max, a.Int("take-max"));
  SSC_ASSIGN_OR_RETURN(double take_delay_ms, a.Float("take-delay-ms"));
  if (take_max < 1 || take_max > 4096) return InvalidArgument("--take-max must be in 1..4096");
  if (take_delay_ms < 0) return InvalidArgument("--take-delay-ms must be >= 0");
  const bool verify = a.f.Has("verify");
  const double start = MonotonicSeconds();
  double first = 0, last = 0;
  uint64_t received = 0, bytes = 0, mismatches = 0;
  std::string first_mismatch;
  std::set<std::pair<uint32_t, uint64_t>> writers;
  // Per writer (actor, run): the sequence numbers seen, to name what went missing.
  std::map<std::pair<uint32_t, uint64_t>, std::set<uint64_t>> seen;
  std::vector<Loaned<Msg>> batch;
  // Bytes received in each whole second after the first sample: the steady rate is the median
  // of the full seconds between the first and the last (ddsperf's per-second method).
  std::vector<double> second_bytes;
  bool cancelled = false;
  while (expect == 0 || int64_t(received) < expect) {
    const double now = MonotonicSeconds();
    double left = start + seconds - now;
    if (idle_s > 0 && received > 0) left = std::min(left, last + idle_s - now);
    if (left <= 0) break;
    batch.clear();
    auto n = reader.Take(batch, int(take_max), std::min(left, 1.0));
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kCancelled) {
        cancelled = true;
        break;
      }
      return n.status();
    }
    if (*n == 0) continue;
    const double t = MonotonicSeconds();
    if (received == 0) first = t;
    last = t;
    for (const auto& m : batch) {
      ++received;
      bytes += bytes_of(*m);
      const size_t sec = size_t(t - first);
      if (second_bytes.size() <= sec) second_bytes.resize(sec + 1, 0.0);
      second_bytes[sec] += double(bytes_of(*m));
      writers.insert({m->actor_id, m->run_id});
      seen[{m->actor_id, m->run_id}].insert(m->sequence);
      if (verify) {
        std::string diff = check(*m);
        if (!diff.empty()) {
          if (mismatches++ == 0) first_mismatch = diff;
        }
      }
    }
    batch.clear();  // the loans go back before the (simulated) slow consumer's work
    // A slow consumer (a learner training on its batch): the reader's queue fills up and the
    // writers block in dds_write (backpressure).
    if (take_delay_ms > 0 && Shutdown::SleepFor(take_delay_ms / 1000.0)) {
      cancelled = true;
      break;
    }
  }
  batch.clear();
  const double span = last - first;
  JsonObject o;
  o.Add("mode", mode).Add("received", received).Add("rejected", node.rejects().Total());
  o.Add("rejects", node.rejects().ToJson()).Add("writers", int64_t(writers.size()));
  o.Add("verified", verify).Add("mismatches", mismatches).Add("seconds", MonotonicSeconds() - start);
  o.Add("cancelled", cancelled);
  // Sequences are 0, 1, 2, ... per writer: report the holes below each writer's newest.
  std::vector<std::string> missing;
  uint64_t missing_total = 0;
  for (const auto& [w, seqs] : seen) {
    for (uint64_t q = 0, k = 0; q <= *seqs.rbegin(); ++q) {
      if (seqs.count(q)) continue;
      ++missing_total;
      if (k++ < 5) missing.push_back(std::to_string(w.first) + ":" + std::to_string(q));
    }
  }
  std::string first_missing;
  for (const std::string& m : missing) first_missing += (first_missing.empty() ? "" : ",") + m;
  o.Add("missing_sequences", missing_total).Add("first_missing", first_missing);
  o.Add("payload_bytes", received ? double(bytes) / double(received) : 0.0);
  o.Add("samples_per_s", received > 1 && span > 0 ? double(received - 1) / span : 0.0);
  o.Add("bytes_per_s", received > 1 && span > 0 ? double(bytes) * double(received - 1) / double(received) / span : 0.0);
  // Full seconds only: drop the first (ramp-up) and the last (partial).
  std::vector<double> steady;
  if (second_bytes.size() >= 3) steady.assign(second_bytes.begin() + 1, second_bytes.end() - 1);
  std::sort(steady.begin(), steady.end());
  o.Add("steady_seconds", int64_t(steady.size()));
  o.Add("steady_bytes_per_s", steady.empty() ? 0.0 : steady[steady.size() / 2]);
  PrintJson(o);
  if (mismatches > 0) return DataLoss(std::to_string(mismatches) + " samples differ from what was sent (first: " + first_mismatch + ")");
  if (!cancelled && expect > 0 && int64_t(received) < expect) {
    return Unavailable("received " + std::to_string(received) + " of " + std::to_string(expect) +
                       " expected samples within " + std::to_string(seconds) + " s");
  }
  return Status::Ok();
}

size_t TrajectoryBytes(const Trajectory& t) { return ContentBytes(ViewOf(t)); }

Status Pub(const Args& a, Node& node, uint32_t actor_id) {
  SSC_ASSIGN_OR_RETURN(TrajectoryShape shape, ShapeFromFlags(a));
  SSC_ASSIGN_OR_RETURN(auto writer, node.TrajectoryWriter());
  SyntheticTrajectory synth(shape, actor_id);
  const uint64_t run = node.run_id();
  // As an actor does: the observations are sent from the pool buffer, not copied first.
  auto send = [&](uint64_t seq) {
    const Trajectory& m = synth.Make(run, seq);
    return writer.WriteShared(m, synth.observations, synth.room_before(), synth.room_after());
  };
  return PublishLoop(a, writer, send, synth.PayloadBytes(), "pub", actor_id);
}

Status Sub(const Args& a, Node& node) {
  SSC_ASSIGN_OR_RETURN(TrajectoryShape shape, ShapeFromFlags(a));
  SSC_ASSIGN_OR_RETURN(auto reader, node.TrajectoryReader(shape));
  std::map<uint32_t, std::unique_ptr<SyntheticTrajectory>> expected;
  auto check = [&](const Trajectory& t) {
    auto& e = expected[t.actor_id];
    if (!e) e = std::make_unique<SyntheticTrajectory>(shape, t.actor_id);
    return CompareSynthetic(t, *e);
  };
  return SubscribeLoop(a, node, reader, check, TrajectoryBytes, "sub");
}

// What a malformed episode result of each --corrupt kind looks like; each is named for the
// reason a receiver's validator counts it under. Sizes stay those of a valid sample
// (`spare` holds G+1 floats) so the writer itself never refuses one.
Status Corrupt(std::string_view kind, EpisodeResult& m, SyntheticEpisode& synth, std::vector<float>& spare) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  if (kind == "none") return Status::Ok();
  if (kind == "wrong_schema") {
    m.schema = kSchemaVersion + 1;
  } else if (kind == "bad_length") {
    m.goal._length = synth.shape.goal_dim > 0 ? uint32_t(synth.shape.goal_dim - 1) : 0;
    if (synth.shape.goal_dim == 0) return InvalidArgument("--corrupt bad_length needs a goal dimension");
  } else if (kind == "oversized") {
    spare.assign(synth.goal.size() + 1, 0.f);
    Borrow(m.goal, spare);
  } else if (kind == "non_finite") {
    synth.goal.at(0) = nan;
  } else if (kind == "goal_out_of_box") {
    synth.goal.at(0) = 1e30f;
  } else if (kind == "achieved_goal_out_of_box") {
    m.has_achieved_goal = true;
    Borrow(m.achieved_goal, synth.achieved_goal);
    synth.achieved_goal.at(0) = 1e30f;
  } else if (kind == "desired_goal_out_of_box") {
    Borrow(m.desired_goal, synth.desired_goal);
    synth.desired_goal.at(0) = -1e30f;
  } else if (kind == "bad_feasibility") {
    m.feasibility = 2.f;
  } else if (kind == "bad_version") {
    m.solver_version = -5;
  } else if (kind == "bad_episode_length") {
    m.episode_length = 0;
  } else if (kind == "conditioning_out_of_range") {
    synth.conditioning.at(0) = 1e6f;
  } else {
    return InvalidArgument("--corrupt: unknown kind '" + std::string(kind) + "'");
  }
  return Status::Ok();
}

Status EpisodePub(const Args& a, const Config& cfg, Node& node, uint32_t actor_id) {
  SSC_ASSIGN_OR_RETURN(EpisodeShape shape, EpisodeShapeFromFlags(a, cfg));
  std::vector<std::string_view> kinds;
  const std::string_view list = a.f.Get("corrupt");
  for (size_t i = 0; i <= list.size();) {
    const size_t j = std::min(list.find(',', i), list.size());
    if (j > i) kinds.push_back(list.substr(i, j - i));
    i = j + 1;
  }
  if (kinds.empty()) return InvalidArgument("--corrupt needs at least one kind (none: valid samples)");
  SSC_ASSIGN_OR_RETURN(auto writer, node.EpisodeResultWriter());
  SyntheticEpisode synth(shape, actor_id);
  const uint64_t run = node.run_id();
  const size_t bytes = synth.first_observation.size() + 4 * (synth.conditioning.size() + 2 * synth.goal.size());
  std::vector<float> spare;
  std::map<std::string, uint64_t, std::less<>> sent_by_kind;
  const auto send = [&](uint64_t seq) {
    EpisodeResult m = synth.Make(run, seq);
    const std::string_view kind = kinds[seq % kinds.size()];
    SSC_RETURN_IF_ERROR(Corrupt(kind, m, synth, spare));
    SSC_RETURN_IF_ERROR(writer.Write(m));
    ++sent_by_kind[std::string(kind)];
    return Status::Ok();
  };
  SSC_RETURN_IF_ERROR(PublishLoop(a, writer, send, bytes, "episode-pub", actor_id));
  if (kinds.size() > 1 || kinds[0] != "none") {
    JsonObject o;
    for (const auto& [k, n] : sent_by_kind) o.Add(k, n);
    PrintJson(JsonObject().Add("mode", "episode-pub-kinds").Add("sent_by_kind", o));
  }
  return Status::Ok();
}

Status EpisodeSub(const Args& a, const Config& cfg, Node& node) {
  SSC_ASSIGN_OR_RETURN(EpisodeShape shape, EpisodeShapeFromFlags(a, cfg));
  SSC_ASSIGN_OR_RETURN(auto reader, node.EpisodeResultReader(shape));
  std::map<uint32_t, std::unique_ptr<SyntheticEpisode>> expected;
  auto check = [&](const EpisodeResult& e) {
    auto& x = expected[e.actor_id];
    if (!x) x = std::make_unique<SyntheticEpisode>(shape, e.actor_id);
    return CompareSynthetic(e, *x);
  };
  auto bytes = [](const EpisodeResult& e) {
    return size_t(e.first_observation._length + 4 * (e.conditioning._length + e.goal._length + e.achieved_goal._length));
  };
  return SubscribeLoop(a, node, reader, check, bytes, "episode-sub");
}

Result<ParamsTopic> WhichParams(const Args& a) {
  const std::string& w = a.f.Get("params");
  if (w == "solver") return ParamsTopic::kSolver;
  if (w == "setter") return ParamsTopic::kSetter;
  return InvalidArgument("--params '" + w + "' must be solver or setter");
}

Status ParamsPub(const Args& a, Node& node) {
  SSC_ASSIGN_OR_RETURN(int64_t versions, a.Int("versions"));
  SSC_ASSIGN_OR_RETURN(int64_t size, a.Int("blob-size"));
  SSC_ASSIGN_OR_RETURN(int64_t hash, a.Int("layout-hash"));
  SSC_ASSIGN_OR_RETURN(double interval, a.Float("interval-s"));
  SSC_ASSIGN_OR_RETURN(double linger, a.Float("linger-s"));
  SSC_ASSIGN_OR_RETURN(ParamsTopic which, WhichParams(a));
  if (size < 0) return InvalidArgument("--blob-size must be >= 0");
  SSC_ASSIGN_OR_RETURN(auto writer, node.ParametersWriter(which));
  SyntheticParameters synth(static_cast<size_t>(size));
  const double start = MonotonicSeconds();
  for (int64_t v = 1; v <= versions && !Shutdown::Requested(); ++v) {
    SSC_RETURN_IF_ERROR(writer.Write(synth.Make(node.run_id(), v, uint64_t(hash))));
    if (interval > 0 && v < versions) Shutdown::SleepFor(interval);
  }
  JsonObject o;
  o.Add("mode", "params-pub").Add("published", versions).Add("last_version", versions);
  o.Add("blob_floats", size).Add("seconds", MonotonicSeconds() - start);
  PrintJson(o);  // the test starts its late joiner once this line is out
  Shutdown::SleepFor(linger);
  return Status::Ok();
}

Status ParamsSub(const Args& a, Node& node) {
  SSC_ASSIGN_OR_RETURN(int64_t size, a.Int("blob-size"));
  SSC_ASSIGN_OR_RETURN(int64_t hash, a.Int("layout-hash"));
  SSC_ASSIGN_OR_RETURN(double seconds, a.Float("seconds"));
  SSC_ASSIGN_OR_RETURN(double settle, a.Float("settle-s"));
  SSC_ASSIGN_OR_RETURN(int64_t expect_version, a.Int("expect-version"));
  SSC_ASSIGN_OR_RETURN(ParamsTopic which, WhichParams(a));
  SSC_ASSIGN_OR_RETURN(auto reader, node.ParametersReader(which, uint64_t(hash), size_t(size)));
  SyntheticParameters synth(static_cast<size_t>(size));
  std::vector<int64_t> versions;
  uint64_t mismatches = 0;
  const double start = MonotonicSeconds();
  double first_at = -1;
  std::vector<Loaned<Parameters>> got;
  while (true) {
    const double now = MonotonicSeconds();
    double end = first_at >= 0 ? first_at + settle : start + seconds;
    if (now >= end) break;
    got.clear();
    auto n = reader.Take(got, 8, end - now);
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kCancelled) break;
      return n.status();
    }
    for (const auto& p : got) {
      if (first_at < 0) first_at = MonotonicSeconds();
      versions.push_back(p->version);
      if (!CompareSynthetic(*p, synth).empty()) ++mismatches;
    }
  }
  JsonObject o;
  std::vector<double> vs(versions.begin(), versions.end());
  o.Add("mode", "params-sub").Add("versions", vs).Add("mismatches", mismatches);
  o.Add("rejected", node.rejects().Total()).Add("rejects", node.rejects().ToJson());
  o.Add("first_after_s", first_at >= 0 ? first_at - start : -1.0);
  PrintJson(o);
  if (mismatches > 0) return DataLoss("a parameter snapshot differs from what was published");
  if (expect_version >= 0) {
    if (versions.size() != 1 || versions[0] != expect_version) {
      return FailedPrecondition("expected exactly version " + std::to_string(expect_version) + ", got " +
                                std::to_string(versions.size()) + " snapshots");
    }
  }
  return Status::Ok();
}

Status StatusMode(const Args& a, Node& node) {
  SSC_ASSIGN_OR_RETURN(int64_t peers, a.Int("peers"));
  SSC_ASSIGN_OR_RETURN(double seconds, a.Float("seconds"));
  SSC_ASSIGN_OR_RETURN(double linger, a.Float("linger-s"));
  SSC_ASSIGN_OR_RETURN(auto writer, node.StatusWriter());
  SSC_ASSIGN_OR_RETURN(auto reader, node.StatusReader());
  std::set<std::pair<std::string, uint32_t>> seen;
  const double start = MonotonicSeconds();
  double all_seen_at = -1;
  std::vector<Loaned<StatusMessage>> got;
  uint64_t beats = 0;
  while (!Shutdown::Requested()) {
    const double now = MonotonicSeconds();
    if (all_seen_at >= 0 ? now - all_seen_at >= linger : now - start >= seconds) break;
    JsonObject c;
    c.Add("beats", beats++).Add("seen", int64_t(seen.size()));
    SSC_RETURN_IF_ERROR(node.PublishStatus(writer, c.Str()));
    got.clear();
    auto n = reader.Take(got, 64, 0.2);
    if (!n.ok()) {
      if (n.status().code() == StatusCode::kCancelled) break;
      return n.status();
    }
    for (const auto& s : got) seen.insert({s->role, s->id});
    if (all_seen_at < 0 && int64_t(seen.size()) >= peers) all_seen_at = MonotonicSeconds();
  }
  JsonObject o;
  o.Add("mode", "status").Add("id", int64_t(node.id())).Add("seen", int64_t(seen.size()));
  o.Add("all_seen_after_s", all_seen_at >= 0 ? all_seen_at - start : -1.0);
  PrintJson(o);
  if (int64_t(seen.size()) < peers) {
    return Unavailable("saw " + std::to_string(seen.size()) + " of " + std::to_string(peers) + " processes within " +
                       std::to_string(seconds) + " s");
  }
  return Status::Ok();
}

Status Run(int argc, char** argv) {
  Flags flags("dds_probe", "pub | sub | episode-pub | episode-sub | params-pub | params-sub | status | xml: "
                           "checks DDS transport between processes (one JSON line on stdout)");
  flags.AllowPositional()
      .Value("size-steps", "100", "unroll length T of synthetic trajectories")
      .Value("height", "72", "observation height H")
      .Value("width", "96", "observation width W")
      .Value("channels", "3", "observation channels C")
      .Value("actions", "8", "number of actions A")
      .Value("goal-dim", "3", "goal dimension G")
      .Value("state-size", "512", "LSTM state size S")
      .Value("cond-size", "48", "episode conditioning length")
      .Switch("env-shape", "episode-pub / episode-sub: shapes, goal box and step limit of the config's env")
      .Value("corrupt", "none",
             "episode-pub: comma-separated kinds, sample k gets kind k mod n: none, wrong_schema, bad_length, "
             "oversized, non_finite, goal_out_of_box, achieved_goal_out_of_box, desired_goal_out_of_box, "
             "bad_feasibility, bad_version, bad_episode_length, conditioning_out_of_range")
      .Value("rate", "0", "samples per second to publish (0: as fast as possible)")
      .Value("seconds", "10", "how long to publish / how long to wait at most")
      .Value("count", "0", "publish this many samples then stop (0: run for --seconds)")
      .Value("readers", "1", "publishers wait for this many matched readers first")
      .Value("wait-s", "10", "how long a publisher waits for readers")
      .Value("actor-id", "0", "actor id (key) of this publisher / status id")
      .Value("expect", "0", "subscriber: stop after this many samples; fewer is an error")
      .Value("idle-s", "0", "subscriber: stop this long after the last sample (0: off)")
      .Value("take-max", "64", "subscriber: at most this many samples per take")
      .Value("take-delay-ms", "0", "subscriber: sleep this long after each take (a slow consumer)")
      .Switch("verify", "subscriber: regenerate each sample and compare byte for byte")
      .Value("params", "solver", "parameters topic: solver | setter")
      .Value("versions", "5", "params-pub: versions to publish (1..K)")
      .Value("blob-size", "1000", "parameter floats")
      .Value("layout-hash", "12345", "parameter layout hash (reader expects the same)")
      .Value("interval-s", "0.05", "params-pub: seconds between versions")
      .Value("linger-s", "5", "params-pub / status: keep serving this long")
      .Value("hold-s", "0", "pub / episode-pub: keep the writer this long after the last acknowledgement")
      .Value("settle-s", "1", "params-sub: keep listening this long after the first snapshot")
      .Value("expect-version", "-1", "params-sub: exactly this one version must arrive")
      .Value("peers", "1", "status: processes (this one included) that must be seen");
  SSC_RETURN_IF_ERROR(flags.Parse(argc, argv));
  if (flags.positional().size() != 1) return InvalidArgument("give exactly one mode (see --help)");
  const std::string mode = flags.positional()[0];
  SSC_ASSIGN_OR_RETURN(Config cfg, flags.LoadConfig());
  Args a{flags};
  SSC_ASSIGN_OR_RETURN(int64_t actor_id, a.Int("actor-id"));
  if (mode == "xml") {
    SSC_ASSIGN_OR_RETURN(TransportSettings t, TransportFromConfig(cfg));
    std::printf("%s\n", CycloneXml(t).c_str());
    return Status::Ok();
  }
  static const std::set<std::string> kModes = {"pub", "sub", "episode-pub", "episode-sub", "params-pub", "params-sub", "status"};
  if (!kModes.count(mode)) return InvalidArgument("unknown mode '" + mode + "' (see --help)");
  Shutdown::Install();
  SSC_ASSIGN_OR_RETURN(auto node, Node::Create(cfg, "probe", uint32_t(actor_id)));
  if (mode == "pub") return Pub(a, *node, uint32_t(actor_id));
  if (mode == "sub") return Sub(a, *node);
  if (mode == "episode-pub") return EpisodePub(a, cfg, *node, uint32_t(actor_id));
  if (mode == "episode-sub") return EpisodeSub(a, cfg, *node);
  if (mode == "params-pub") return ParamsPub(a, *node);
  if (mode == "params-sub") return ParamsSub(a, *node);
  return StatusMode(a, *node);
}

}  // namespace
}  // namespace ssc::dds

int main(int argc, char** argv) { return ssc::ExitWithError("dds_probe", ssc::dds::Run(argc, argv)); }
