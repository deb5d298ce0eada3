#include "common/process/process.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "common/base/log.h"
#include "common/base/rng.h"
#include "common/process/heap_trim.h"

namespace ssc::process {

int Main(int argc, char** argv, const ProgramSpec& spec, const RoleBody& body) {
  Flags flags(spec.name, spec.summary);
  if (spec.declare_flags) spec.declare_flags(flags);
  if (Status s = flags.Parse(argc, argv); !s.ok()) return ExitWithError(spec.name, s);
  Result<Config> cfg = flags.LoadConfig();
  if (!cfg.ok()) return ExitWithError(spec.name, cfg.status());
  return ExitWithError(spec.name, body(*cfg, flags));
}

// ---------------------------------------------------------------------------------------------

// ---------------------------------------------------------------------------------------------
// The status heartbeat.

class StatusService {
 public:
  // `listen`: also read the others' heartbeats (a roster of peers, passed on as late peers).
  static Result<std::unique_ptr<StatusService>> Start(dds::Node& node, const Config& cfg, std::string_view state,
                                                      bool listen) {
    SSC_ASSIGN_OR_RETURN(auto writer, node.StatusWriter());
    std::unique_ptr<StatusService> s(new StatusService(node, std::move(writer)));
    if (listen) {
      SSC_ASSIGN_OR_RETURN(auto reader, node.StatusReader());
      s->reader_.emplace(std::move(reader));
    }
    s->local_.experiment = cfg.Str("experiment.name");
    s->local_.run_id = fmt::format("{:016x}", node.run_id());
    s->local_.started_ms = static_cast<int64_t>(WallSeconds() * 1000.0);
    s->local_.heartbeat_s = cfg.Float("status.heartbeat_s");
    s->local_.state = std::string(state);
    s->roster_ = Roster(s->local_.run_id);
    s->heap_trimmer_ = HeapTrimmer(cfg.Float("process.heap_trim_s"), MonotonicSeconds());
    s->thread_ = std::thread([p = s.get()] { p->Loop(); });
    return s;
  }
  StatusService(const StatusService&) = delete;
  StatusService& operator=(const StatusService&) = delete;
  // The last heartbeat says how the process ended: stopped, or refused.
  ~StatusService() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
      if (local_.state != kRefused) local_.state = std::string(kStopped);
    }
    cv_.notify_all();
    thread_.join();
    std::lock_guard<std::mutex> lock(mu_);
    BeatLocked(MonotonicSeconds());
    if (heap_trimmer_.trims() > 0) {
      log::Info("heap trimmed {} times, {:.1f} ms in total; resident {:.1f} MB", heap_trimmer_.trims(),
                heap_trimmer_.seconds() * 1e3, static_cast<double>(ResidentBytes()) / (1 << 20));
    }
  }

  double heartbeat_s() const { return local_.heartbeat_s; }
  void SetState(std::string_view state, std::string waiting_for) {
    std::lock_guard<std::mutex> lock(mu_);
    local_.state = std::string(state);
    local_.waiting_for = std::move(waiting_for);
  }
  void SetVitals(const Vitals& v) {
    std::lock_guard<std::mutex> lock(mu_);
    local_.vitals.Merge(v);
  }
  void BeatNow(std::string detail_json) {
    std::lock_guard<std::mutex> lock(mu_);
    local_.detail_json = std::move(detail_json);
    BeatLocked(MonotonicSeconds());
  }
  // This process as its peers see it (for the start-up order of two learners).
  PeerStatus Self() const {
    PeerStatus p;
    p.role = node_.role();
    p.host = node_.host();
    p.pid = static_cast<int64_t>(getpid());
    p.run_id = local_.run_id;
    p.started_ms = local_.started_ms;
    return p;
  }
  // The processes of `role` heard directly at or after `since` (monotonic seconds), newest
  // heartbeats included.
  std::vector<PeerStatus> HeardSince(const std::string& role, double since) {
    std::lock_guard<std::mutex> lock(mu_);
    const double now = MonotonicSeconds();
    Drain(now);
    std::vector<PeerStatus> out;
    for (const Roster::Entry* e : roster_.Entries(now)) {
      if (e->status.role == role && e->last_direct && *e->last_direct >= since) out.push_back(e->status);
    }
    return out;
  }

 private:
  StatusService(dds::Node& node, dds::TopicWriter<dds::StatusMessage> w) : node_(node), writer_(std::move(w)) {}

  void Loop() {
    std::unique_lock<std::mutex> lock(mu_);
    while (!stop_) {
      BeatLocked(MonotonicSeconds());
      cv_.wait_for(lock, std::chrono::duration<double>(local_.heartbeat_s), [this] { return stop_; });
      if (stop_) break;
      // Unlocked: the role's threads never wait for a trim to set their state or vitals.
      lock.unlock();
      heap_trimmer_.MaybeTrim(MonotonicSeconds());
      lock.lock();
    }
  }

  // Every heartbeat that has arrived, into the roster (never waits).
  void Drain(double now) {
    if (!reader_) return;
    constexpr int kChunk = 64;
    for (int round = 0; round < 64; ++round) {
      got_.clear();
      Result<int> n = reader_->Take(got_, kChunk, 0.0);
      if (!n.ok()) break;  // kCancelled once shutdown is requested and nothing is left
      for (const auto& m : got_) {
        const dds::StatusMessage& s = m.get();
        Result<PeerStatus> p = ParseStatus({s.role, s.id, s.host, s.pid, s.uptime_s, s.counters_json, s.last_error});
        if (p.ok() && p->experiment == local_.experiment) roster_.Observe(*p, now);
      }
      got_.clear();
      if (*n < kChunk) break;
    }
  }

  void BeatLocked(double now) {
    Drain(now);
    LocalStatus out = local_;
    if (Shutdown::Requested() && (out.state == kRunning || out.state == kWaiting || out.state == kStarting)) {
      out.state = std::string(kStopping);
    }
    out.dds_rejected = node_.rejects().Snapshot();
    out.late = roster_.Late(now);
    std::string last_error;
    if (const std::optional<log::Problem> p = log::LastProblem()) {
      last_error = p->message;
      out.last_error_age_s = std::max(0.0, WallSeconds() - p->unix_s);
    }
    (void)node_.PublishStatus(writer_, StatusJson(out), last_error);
  }

  dds::Node& node_;
  dds::TopicWriter<dds::StatusMessage> writer_;
  std::optional<dds::TopicReader<dds::StatusMessage>> reader_;
  std::vector<dds::Loaned<dds::StatusMessage>> got_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool stop_ = false;
  LocalStatus local_;
  Roster roster_;
  HeapTrimmer heap_trimmer_{0.0, 0.0};  // the loop thread's only
  std::thread thread_;  // last: started once everything it uses exists
};

// ---------------------------------------------------------------------------------------------

Result<std::unique_ptr<Runtime>> Runtime::Start(const Config& cfg, const std::string& role, uint32_t id,
                                                bool indexed) {
  std::unique_ptr<Runtime> rt(new Runtime(cfg));
  rt->name_ = indexed ? role + "_" + std::to_string(id) : role;
  SSC_ASSIGN_OR_RETURN(rt->ctx_, StartProcess(cfg, rt->name_));
  rt->start_s_ = MonotonicSeconds();
  SSC_ASSIGN_OR_RETURN(rt->node_, dds::Node::Create(cfg, role, id,
                                                    {/*xml_copy_path=*/rt->ctx_.run_dir.path() + "/cyclonedds." +
                                                     rt->name_ + ".xml"}));
  SSC_RETURN_IF_ERROR(rt->StartStatus(kRunning, /*listen=*/false));
  return rt;
}

Result<std::unique_ptr<Runtime>> Runtime::StartSingle(const Config& cfg, const std::string& role) {
  Shutdown::Install();
  std::unique_ptr<Runtime> rt(new Runtime(cfg));
  rt->name_ = role;
  rt->start_s_ = MonotonicSeconds();
  // The node first, without its XML copy: a refused learner leaves the run directory of the
  // one that runs as it was (log, metrics, config, checkpoints).
  SSC_ASSIGN_OR_RETURN(rt->node_, dds::Node::Create(cfg, role, 0));
  SSC_RETURN_IF_ERROR(rt->StartStatus(kStarting, /*listen=*/true));
  SSC_RETURN_IF_ERROR(rt->ClaimSingle());
  SSC_ASSIGN_OR_RETURN(rt->ctx_, StartProcess(cfg, rt->name_));
  const std::string xml_copy = rt->ctx_.run_dir.path() + "/cyclonedds." + rt->name_ + ".xml";
  std::ofstream(xml_copy, std::ios::trunc) << dds::CycloneXml(rt->node_->transport()) << "\n";
  log::Info("the only {} of experiment '{}': no other heard in {:.1f} s", role, cfg.Str("experiment.name"),
            MonotonicSeconds() - rt->start_s_);
  rt->SetState(kRunning);
  return rt;
}

Status Runtime::StartStatus(std::string_view state, bool listen) {
  SSC_ASSIGN_OR_RETURN(status_, StatusService::Start(*node_, cfg_, state, listen));
  return Status::Ok();
}

Status Runtime::ClaimSingle() {
  const double since = MonotonicSeconds();
  const std::string& role = node_->role();
  const std::string experiment = cfg_.Str("experiment.name");
  if (Shutdown::SleepFor(kClaimBeats * status_->heartbeat_s())) {
    return Cancelled("stopped while checking for another " + role);
  }
  const PeerStatus self = status_->Self();
  for (const PeerStatus& p : status_->HeardSince(role, since)) {
    if (p.state == kStopped || p.state == kRefused) continue;
    if (p.state == kStarting && StartsBefore(self, p)) continue;  // it gives way to this one
    status_->SetState(kRefused, "");
    if (p.state == kStarting) {
      return FailedPrecondition(fmt::format(
          "another {} is starting in experiment '{}' at the same time and goes first: host {}, pid {} (one {} per "
          "experiment)",
          role, experiment, p.host, p.pid, role));
    }
    return FailedPrecondition(fmt::format(
        "a {} already runs in experiment '{}': host {}, pid {}, up {} (one {} per experiment: stop it first, or use "
        "another experiment.name)",
        role, experiment, p.host, p.pid, FormatDuration(p.uptime_s), role));
  }
  return Status::Ok();
}

Runtime::Runtime(const Config& cfg) : cfg_(cfg) {}

Runtime::~Runtime() {
  status_.reset();
  ctx_.metrics.Flush();
}

uint64_t Runtime::Seed(uint64_t salt, bool per_run) const {
  const uint64_t seed = static_cast<uint64_t>(cfg_.Int("experiment.seed"));
  return DeriveSeed(per_run ? seed ^ node_->run_id() : seed, salt);
}

void Runtime::Report(JsonObject fields) {
  fields.Add("rejected", node_->rejects().ToJson());
  ctx_.metrics.Write(fields);
}

void Runtime::SetVitals(const Vitals& vitals) { status_->SetVitals(vitals); }

void Runtime::SetState(std::string_view state, std::string waiting_for) {
  status_->SetState(state, std::move(waiting_for));
}

void Runtime::Heartbeat(const JsonObject& fields) { status_->BeatNow(fields.Str()); }

// ---------------------------------------------------------------------------------------------

Checkpointer::Checkpointer(const RunDir& run_dir, const std::string& model, int keep, double interval_s,
                           int64_t every_updates)
    : model_(model), dir_(run_dir.CheckpointDir() + "/" + model, keep), interval_(interval_s),
      every_updates_(every_updates) {}

Result<std::optional<nn::Checkpoint>> Checkpointer::Start(bool resume) {
  if (resume) {
    Result<nn::Checkpoint> ckpt = dir_.LoadNewest();
    if (!ckpt.ok()) return ckpt.status().WithContext("--resume");
    return std::optional<nn::Checkpoint>(std::move(*ckpt));
  }
  char label[32];
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  std::strftime(label, sizeof label, "%Y%m%d-%H%M%S", &tm);
  const size_t n = dir_.List().size();
  SSC_ASSIGN_OR_RETURN(std::filesystem::path moved, dir_.SetAside(label));
  if (!moved.empty())
    log::Info("fresh start: an earlier run's {} checkpoints ({}) moved to {} (--resume continues a run)", model_, n,
              moved.string());
  return std::optional<nn::Checkpoint>();
}

Status Checkpointer::MaybeSave(int64_t step, const std::function<nn::Checkpoint()>& make) {
  const double now = MonotonicSeconds();
  const bool by_updates = every_updates_ > 0 && step % every_updates_ == 0 && step != last_saved_step_;
  if (by_updates) return Save(step, make(), "every_updates");
  if (interval_.Due(now)) return Save(step, make(), "interval");
  return Status::Ok();
}

Status Checkpointer::Save(int64_t step, const nn::Checkpoint& ckpt, const char* why) {
  const double t0 = MonotonicSeconds();
  SSC_RETURN_IF_ERROR(dir_.Save(step, ckpt).WithContext(model_ + " checkpoint"));
  const double now = MonotonicSeconds();
  interval_.Mark(now);
  last_saved_step_ = step;
  log::Info("{} checkpoint at update {} ({}, {:.2f} s)", model_, step, why, now - t0);
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------

Result<ParamPublisher> ParamPublisher::Create(Runtime& rt, dds::ParamsTopic topic, std::string model) {
  SSC_ASSIGN_OR_RETURN(auto w, rt.node().ParametersWriter(topic));
  return ParamPublisher(std::move(w), rt.run_id(), std::move(model));
}

Status ParamPublisher::Publish(int64_t version, std::span<const float> blob, uint64_t layout_hash) {
  dds::Parameters m{};
  m.learner_run_id = run_id_;
  m.version = version;
  m.schema = dds::kSchemaVersion;
  m.layout_hash = layout_hash;
  dds::Borrow(m.model, model_);
  dds::Borrow(m.blob, blob);
  SSC_RETURN_IF_ERROR(writer_.Write(m));
  published_version_ = version;
  return Status::Ok();
}

Result<ParamSubscriber> ParamSubscriber::Create(Runtime& rt, dds::ParamsTopic topic, std::string what,
                                                uint64_t layout_hash, size_t num_params, std::string model) {
  SSC_ASSIGN_OR_RETURN(auto r, rt.node().ParametersReader(topic, layout_hash, num_params, std::move(model)));
  return ParamSubscriber(std::move(r), std::move(what));
}

Result<bool> ParamSubscriber::Poll(double wait_s, const ParamLoader& load) {
  std::optional<dds::Loaned<dds::Parameters>> newest;
  if (wait_s > 0.0) {
    std::vector<dds::Loaned<dds::Parameters>> got;
    SSC_ASSIGN_OR_RETURN(int n, reader_.Take(got, 16, wait_s));
    if (n > 0) newest.emplace(got.back());
  } else {
    SSC_ASSIGN_OR_RETURN(newest, reader_.TakeNewest());
  }
  if (!newest) return false;
  const dds::Parameters& p = newest->get();
  if (p.learner_run_id == learner_run_id_ && p.version <= version_) return false;
  if (const Status st = load(dds::AsSpan(p.blob), p.layout_hash); !st.ok()) {
    log::Warn("ignoring {} parameters version {}: {}", what_, p.version, st.message());
    return false;
  }
  if (p.learner_run_id != learner_run_id_) {
    log::Info("{} parameters from learner run {:016x}, version {}", what_, p.learner_run_id, p.version);
  }
  learner_run_id_ = p.learner_run_id;
  version_ = p.version;
  ++applied_;
  return true;
}

Status ParamSubscriber::WaitForFirst(Runtime& rt, double report_s, const ParamLoader& load) {
  report_s = std::max(0.1, report_s);
  const double t0 = MonotonicSeconds();
  if (version_ < 0) rt.SetState(kWaiting, what_ + " parameters");
  while (version_ < 0 && !Runtime::StopRequested()) {
    Result<bool> got = Poll(report_s, load);
    if (!got.ok()) {
      if (got.status().code() == StatusCode::kCancelled) return Status::Ok();
      return got.status();
    }
    if (version_ < 0) log::Info("waiting for {} parameters ({:.0f} s)", what_, MonotonicSeconds() - t0);
  }
  rt.SetState(kRunning);
  if (version_ >= 0) log::Info("received {} parameters version {} after {:.1f} s", what_, version_, MonotonicSeconds() - t0);
  return Status::Ok();
}

// ---------------------------------------------------------------------------------------------

Result<EpisodeResultStream> EpisodeResultStream::Create(Runtime& rt, const dds::EpisodeShape& shape) {
  SSC_ASSIGN_OR_RETURN(auto r, rt.node().EpisodeResultReader(shape));
  return EpisodeResultStream(std::move(r));
}

Result<int64_t> EpisodeResultStream::Drain(const std::function<void(const dds::EpisodeResult&)>& fn) {
  return WaitAndDrain(0.0, fn);
}

Result<int64_t> EpisodeResultStream::WaitAndDrain(double timeout_s,
                                                  const std::function<void(const dds::EpisodeResult&)>& fn) {
  constexpr int kChunk = 256;
  int64_t total = 0;
  // Bounded rounds: a flood of results cannot keep the caller from its own work.
  for (int round = 0; round < 16; ++round) {
    got_.clear();
    SSC_ASSIGN_OR_RETURN(int n, reader_.Take(got_, kChunk, round == 0 ? timeout_s : 0.0));
    for (const auto& e : got_) fn(e.get());
    got_.clear();  // returns the loans
    total += n;
    if (n < kChunk) break;
  }
  received_ += total;
  return total;
}

// ---------------------------------------------------------------------------------------------

void SuccessBySource::AddTo(JsonObject& m) const {
  for (dds::GoalSource s : dds::kGoalSources) {
    const double sr = tally_.success_rate(dds::GoalSourceName(s));
    if (sr >= 0.0) m.Add(std::string("success_") + dds::GoalSourceName(s), sr);
  }
  m.Add("episode", tally_.Json());
}

std::string SuccessBySource::ProgressText() const {
  std::string out;
  for (dds::GoalSource s : dds::kGoalSources) {
    const double sr = tally_.success_rate(dds::GoalSourceName(s));
    if (sr >= 0.0) out += fmt::format(" {}={:.2f}", dds::GoalSourceName(s), sr);
  }
  return out.empty() ? " -" : out;
}

}  // namespace ssc::process
