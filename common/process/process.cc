#include "common/process/process.h"

#include <algorithm>
#include <ctime>
#include <filesystem>

#include "common/base/log.h"
#include "common/base/rng.h"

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

Result<std::unique_ptr<Runtime>> Runtime::Start(const Config& cfg, const std::string& role, uint32_t id,
                                                bool indexed) {
  std::unique_ptr<Runtime> rt(new Runtime(cfg));
  rt->name_ = indexed ? role + "_" + std::to_string(id) : role;
  SSC_ASSIGN_OR_RETURN(rt->ctx_, StartProcess(cfg, rt->name_));
  rt->start_s_ = MonotonicSeconds();
  SSC_ASSIGN_OR_RETURN(rt->node_, dds::Node::Create(cfg, role, id,
                                                    {/*xml_copy_path=*/rt->ctx_.run_dir.path() + "/cyclonedds." +
                                                     rt->name_ + ".xml"}));
  SSC_ASSIGN_OR_RETURN(auto sw, rt->node_->StatusWriter());
  rt->status_writer_.emplace(std::move(sw));
  return rt;
}

Runtime::~Runtime() { ctx_.metrics.Flush(); }

uint64_t Runtime::Seed(uint64_t salt, bool per_run) const {
  const uint64_t seed = static_cast<uint64_t>(cfg_.Int("experiment.seed"));
  return DeriveSeed(per_run ? seed ^ node_->run_id() : seed, salt);
}

void Runtime::Report(JsonObject fields) {
  fields.Add("rejected", node_->rejects().ToJson());
  ctx_.metrics.Write(fields);
  (void)node_->PublishStatus(*status_writer_, fields.Str());
}

void Runtime::Heartbeat(const JsonObject& fields) { (void)node_->PublishStatus(*status_writer_, fields.Str()); }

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
  while (version_ < 0 && !Runtime::StopRequested()) {
    Result<bool> got = Poll(report_s, load);
    if (!got.ok()) {
      if (got.status().code() == StatusCode::kCancelled) return Status::Ok();
      return got.status();
    }
    if (version_ < 0) {
      log::Info("waiting for {} parameters ({:.0f} s)", what_, MonotonicSeconds() - t0);
      rt.Heartbeat(JsonObject().Add("waiting_for", what_));
    }
  }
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
