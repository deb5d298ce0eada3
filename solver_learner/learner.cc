#include "solver_learner/learner.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <vector>

#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/run_dir.h"
#include "common/base/shutdown.h"
#include "common/dds/dds.h"
#include "common/rl/stats.h"
#include "env/env.h"
#include "solver_learner/trainer.h"

namespace ssc::solver {
namespace {

const char* SourceName(uint8_t kind) {
  switch (kind) {
    case 0: return "random";
    case 1: return "oracle";
    case 2: return "setter";
    case 3: return "desired";
    case 4: return "goal_gan";
  }
  return "unknown";
}

using dds::ViewOf;  // a received trajectory as the batch takes it

// Success by goal source from every actor's episode results. Drained between updates on the
// learner's own thread (non-blocking), so episode counts line up with update counts.
class EpisodeMonitor {
 public:
  explicit EpisodeMonitor(dds::TopicReader<dds::EpisodeResult> reader) : reader_(std::move(reader)) {}
  // Takes whatever has arrived (never waits).
  Status Drain() {
    for (int round = 0; round < 16; ++round) {
      got_.clear();
      SSC_ASSIGN_OR_RETURN(int n, reader_.Take(got_, 256, 0.0));
      for (const auto& e : got_) {
        tally_.Add(e->eval ? "eval" : SourceName(e->goal_source), e->reward, e->reward > 0.5f);
        ++episodes_;
      }
      got_.clear();
      if (n < 256) break;
    }
    return Status::Ok();
  }
  // The tally since the previous call.
  rl::EpisodeTally TakeTally() {
    rl::EpisodeTally out = tally_;
    tally_.Reset();
    return out;
  }
  int64_t episodes() const { return episodes_; }

 private:
  dds::TopicReader<dds::EpisodeResult> reader_;
  std::vector<dds::Loaned<dds::EpisodeResult>> got_;
  int64_t episodes_ = 0;
  rl::EpisodeTally tally_;
};

class Learner {
 public:
  Learner(const Config& cfg, const LearnerFlags& flags) : cfg_(cfg), flags_(flags) {}
  Status Init();
  Status Run();

 private:
  Status Publish();
  Status SaveCheckpoint(const char* why);
  void Report(bool final);

  const Config& cfg_;
  LearnerFlags flags_;
  ProcessContext proc_;
  int batch_size_ = 0, unroll_length_ = 0, publish_every_ = 1;
  int64_t max_updates_ = 0, checkpoint_every_ = 0;
  double checkpoint_interval_s_ = 60.0, report_interval_s_ = 5.0;
  BatchShape shape_;
  std::unique_ptr<SolverTrainer> trainer_;
  std::unique_ptr<nn::CheckpointDir> ckpt_dir_;
  std::optional<TrajectoryBatch> batch_;

  std::unique_ptr<dds::Node> node_;
  std::optional<dds::TopicReader<dds::Trajectory>> traj_reader_;
  std::optional<dds::TopicWriter<dds::Parameters>> params_writer_;
  std::optional<dds::TopicWriter<dds::StatusMessage>> status_writer_;
  std::unique_ptr<EpisodeMonitor> episodes_;

  int64_t published_version_ = -1;
  int64_t unknown_version_ = 0;
  int64_t updates_at_start_ = 0;
  // Reporting (since the last report).
  rl::MinMeanMax lag_, loss_total_, loss_policy_, loss_baseline_, loss_entropy_, entropy_, grad_norm_, rho_;
  rl::MinMeanMax value_, queue_wait_;
  rl::RateMeter ups_meter_, fps_meter_;
  double start_s_ = 0.0, last_report_s_ = 0.0, last_ckpt_s_ = 0.0, train_s_ = 0.0, wait_s_ = 0.0;
};

Status Learner::Init() {
  batch_size_ = static_cast<int>(cfg_.Int("learner.batch_size"));
  unroll_length_ = static_cast<int>(cfg_.Int("actor.unroll_length"));
  publish_every_ = static_cast<int>(cfg_.Int("learner.publish_every"));
  max_updates_ = cfg_.Int("learner.max_updates");
  checkpoint_every_ = cfg_.Int("learner.checkpoint_every_updates");
  checkpoint_interval_s_ = cfg_.Float("learner.checkpoint_interval_s");
  report_interval_s_ = cfg_.Float("metrics.report_interval_s");
  if (batch_size_ < 1 || batch_size_ > 4096) return InvalidArgument("learner.batch_size must be in [1, 4096]");
  if (unroll_length_ < 1 || unroll_length_ > 10000) return InvalidArgument("actor.unroll_length must be in [1, 10000]");
  if (publish_every_ < 1) return InvalidArgument("learner.publish_every must be >= 1");
  if (max_updates_ < 0) return InvalidArgument("learner.max_updates must be >= 0");
  if (checkpoint_every_ < 0) return InvalidArgument("learner.checkpoint_every_updates must be >= 0");
  if (!(checkpoint_interval_s_ > 0.0)) return InvalidArgument("learner.checkpoint_interval_s must be > 0");
  if (!(report_interval_s_ > 0.0)) return InvalidArgument("metrics.report_interval_s must be > 0");
  const int64_t keep = cfg_.Int("learner.keep_checkpoints");
  if (keep < 1) return InvalidArgument("learner.keep_checkpoints must be >= 1");

  SSC_ASSIGN_OR_RETURN(proc_, StartProcess(cfg_, "solver_learner"));
  nn::SetNumThreads(static_cast<int>(std::max<int64_t>(1, cfg_.Int("learner.threads"))));
  SSC_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> probe, env::MakeEnv(cfg_.Str("env.name"), cfg_.Map("env.params")));
  const env::EnvSpec spec = probe->spec();
  SSC_ASSIGN_OR_RETURN(models::SolverNetConfig net_config,
                       models::SolverNetConfig::FromConfig(cfg_, spec.height, spec.width, spec.channels,
                                                           spec.num_actions, spec.goal.dim, spec.goal.low,
                                                           spec.goal.high));
  SSC_ASSIGN_OR_RETURN(TrainerOptions options, TrainerOptions::FromConfig(cfg_));
  trainer_ = std::make_unique<SolverTrainer>(net_config, options,
                                             DeriveSeed(static_cast<uint64_t>(cfg_.Int("experiment.seed")), 0x50171E4));
  shape_ = BatchShape{{.unroll_length = unroll_length_, .height = spec.height, .width = spec.width,
                       .channels = spec.channels, .num_actions = spec.num_actions, .goal_dim = spec.goal.dim,
                       .state_size = trainer_->net().state_size()},
                      batch_size_};
  batch_.emplace(shape_);

  ckpt_dir_ = std::make_unique<nn::CheckpointDir>(proc_.run_dir.CheckpointDir() + "/solver", static_cast<int>(keep));
  if (flags_.resume) {
    Result<nn::Checkpoint> ckpt = ckpt_dir_->LoadNewest();
    if (!ckpt.ok()) return ckpt.status().WithContext("--resume");
    SSC_RETURN_IF_ERROR(trainer_->Restore(*ckpt).WithContext("--resume"));
    log::Info("resumed from checkpoint: update {}, {} frames", trainer_->updates(), trainer_->frames());
  }
  updates_at_start_ = trainer_->updates();

  SSC_ASSIGN_OR_RETURN(node_, dds::Node::Create(cfg_, "solver_learner", 0,
                                                {/*xml_copy_path=*/proc_.run_dir.path() + "/cyclonedds.solver_learner.xml"}));
  SSC_ASSIGN_OR_RETURN(auto tr, node_->TrajectoryReader(shape_));
  traj_reader_.emplace(std::move(tr));
  SSC_ASSIGN_OR_RETURN(auto pw, node_->ParametersWriter(dds::ParamsTopic::kSolver));
  params_writer_.emplace(std::move(pw));
  SSC_ASSIGN_OR_RETURN(auto sw, node_->StatusWriter());
  status_writer_.emplace(std::move(sw));
  SSC_ASSIGN_OR_RETURN(auto er, node_->EpisodeResultReader({spec.height, spec.width, spec.channels,
                                                            env::kConditioningSize, spec.goal.dim}));
  episodes_ = std::make_unique<EpisodeMonitor>(std::move(er));
  log::Info("solver_learner run {:016x}: {} ({}x{}x{}), batch {} x unroll {}, {} parameters", node_->run_id(),
            spec.name, spec.height, spec.width, spec.channels, batch_size_, unroll_length_,
            trainer_->store().num_floats());
  return Status::Ok();
}

Status Learner::Publish() {
  nn::ParamStore& store = trainer_->store();
  dds::Parameters m{};
  m.learner_run_id = node_->run_id();
  m.version = trainer_->updates();
  m.schema = dds::kSchemaVersion;
  m.layout_hash = store.layout_hash();
  const std::string model = "solver";
  dds::Borrow(m.model, model);
  dds::Borrow(m.blob, std::span<const float>(store.values()));
  SSC_RETURN_IF_ERROR(params_writer_->Write(m));
  published_version_ = m.version;
  return Status::Ok();
}

Status Learner::SaveCheckpoint(const char* why) {
  const double t0 = MonotonicSeconds();
  SSC_RETURN_IF_ERROR(ckpt_dir_->Save(trainer_->updates(), trainer_->MakeCheckpoint()));
  last_ckpt_s_ = MonotonicSeconds();
  log::Info("checkpoint at update {} ({}, {:.2f} s)", trainer_->updates(), why, last_ckpt_s_ - t0);
  return Status::Ok();
}

void Learner::Report(bool final) {
  const double now = MonotonicSeconds();
  const double ups = ups_meter_.Take(trainer_->updates(), now);
  const double fps = fps_meter_.Take(trainer_->frames(), now);
  const rl::EpisodeTally tally = episodes_->TakeTally();
  const double elapsed = std::max(1e-9, now - start_s_);
  JsonObject m;
  // Seconds since start at full precision ("t", unix seconds, is printed with 6 digits).
  m.Add("elapsed_s", now - start_s_)
      .Add("updates", trainer_->updates())
      .Add("version", published_version_)
      .Add("frames", trainer_->frames())
      .Add("updates_per_s", ups)
      .Add("frames_per_s", fps)
      .Add("policy_lag", lag_.Json())
      .Add("loss", JsonObject()
                       .Add("total", loss_total_.mean())
                       .Add("policy", loss_policy_.mean())
                       .Add("baseline", loss_baseline_.mean())
                       .Add("entropy", loss_entropy_.mean()))
      .Add("entropy", entropy_.mean())
      .Add("grad_norm", grad_norm_.mean())
      .Add("rho", rho_.mean())
      .Add("value", value_.mean())
      .Add("batch_wait_s", queue_wait_.mean())
      .Add("train_fraction", train_s_ / elapsed)
      .Add("episodes", episodes_->episodes())
      .Add("episode", tally.Json())
      .Add("rejected", node_->rejects().ToJson())
      .Add("rejected_unknown_version", unknown_version_);
  std::string succ;
  for (const char* cat : {"random", "oracle", "setter", "desired", "goal_gan", "eval"}) {
    const double sr = tally.success_rate(cat);
    if (sr < 0.0) continue;
    m.Add(std::string("success_") + cat, sr);
    succ += fmt::format(" {}={:.2f}", cat, sr);
  }
  if (final) m.Add("final", true);
  proc_.metrics.Write(m);
  log::Info("update {} ({:.1f}/s, {:.0f} frames/s) lag {:.1f} [{:.0f},{:.0f}] loss {:.3f} entropy {:.3f} success{}",
            trainer_->updates(), ups, fps, lag_.mean(), lag_.min(), lag_.max(), loss_total_.mean(), entropy_.mean(),
            succ.empty() ? " -" : succ);
  (void)node_->PublishStatus(*status_writer_, m.Str());
  for (rl::MinMeanMax* s : {&lag_, &loss_total_, &loss_policy_, &loss_baseline_, &loss_entropy_, &entropy_,
                            &grad_norm_, &rho_, &value_, &queue_wait_}) {
    s->Reset();
  }
  last_report_s_ = now;
}

Status Learner::Run() {
  SSC_RETURN_IF_ERROR(Publish());  // actors start with the current parameters
  start_s_ = last_report_s_ = last_ckpt_s_ = MonotonicSeconds();
  ups_meter_ = rl::RateMeter(start_s_);
  fps_meter_ = rl::RateMeter(start_s_);
  ups_meter_.Take(trainer_->updates(), start_s_);
  fps_meter_.Take(trainer_->frames(), start_s_);
  std::vector<dds::Loaned<dds::Trajectory>> loans;
  Status result = Status::Ok();
  double batch_start = MonotonicSeconds();
  while (!Shutdown::Requested() && (max_updates_ == 0 || trainer_->updates() < max_updates_)) {
    // Fill the batch; any actor, any run: each trajectory carries its own initial state.
    const int before = static_cast<int>(loans.size());
    Result<int> n = traj_reader_->Take(loans, batch_size_ - before, 1.0);
    if (!n.ok()) {
      if (n.status().code() != StatusCode::kCancelled) result = n.status();
      break;
    }
    // Drop trajectories acted with unknown (pre-learner) parameters.
    for (size_t i = static_cast<size_t>(before); i < loans.size();) {
      if (loans[i]->policy_version < 0) {
        if (unknown_version_++ == 0) log::Warn("dropping trajectories with policy_version < 0 (actors acting before parameters)");
        loans.erase(loans.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
    if (static_cast<int>(loans.size()) >= batch_size_) {
      const double t_batch = MonotonicSeconds();
      queue_wait_.Add(t_batch - batch_start);
      wait_s_ += t_batch - batch_start;
      const int64_t version = trainer_->updates();
      for (int b = 0; b < batch_size_; ++b) {
        batch_->SetColumn(b, ViewOf(loans[static_cast<size_t>(b)].get()));
        lag_.Add(static_cast<double>(version - loans[static_cast<size_t>(b)]->policy_version));
      }
      loans.clear();  // returns the loans to the reader
      const UpdateStats st = trainer_->Update(*batch_);
      train_s_ += MonotonicSeconds() - t_batch;
      loss_total_.Add(st.total_loss);
      loss_policy_.Add(st.loss.policy_loss);
      loss_baseline_.Add(st.loss.baseline_loss);
      loss_entropy_.Add(st.loss.entropy_loss);
      entropy_.Add(st.loss.mean_entropy);
      grad_norm_.Add(st.grad_norm);
      rho_.Add(st.loss.mean_rho);
      value_.Add(st.loss.mean_value);
      if (!std::isfinite(st.total_loss)) {
        result = Internal("non-finite loss at update " + std::to_string(trainer_->updates()));
        break;
      }
      if (trainer_->updates() % publish_every_ == 0) {
        if (Status s = Publish(); !s.ok()) log::Warn("publishing parameters: {}", s.message());
      }
      if (checkpoint_every_ > 0 && trainer_->updates() % checkpoint_every_ == 0) {
        SSC_RETURN_IF_ERROR(SaveCheckpoint("every_updates"));
      }
      batch_start = MonotonicSeconds();
    }
    if (Status d = episodes_->Drain(); !d.ok() && d.code() != StatusCode::kCancelled) {
      result = d;
      break;
    }
    const double now = MonotonicSeconds();
    if (now - last_ckpt_s_ >= checkpoint_interval_s_) SSC_RETURN_IF_ERROR(SaveCheckpoint("interval"));
    if (now - last_report_s_ >= report_interval_s_) Report(false);
  }
  loans.clear();
  (void)episodes_->Drain();
  if (published_version_ != trainer_->updates()) (void)Publish();
  Report(true);
  SSC_RETURN_IF_ERROR(SaveCheckpoint(Shutdown::Requested() ? "shutdown" : "end"));
  (void)params_writer_->WaitForAcks(1.0);
  log::Info("solver_learner stopping at update {} ({} this run)", trainer_->updates(),
            trainer_->updates() - updates_at_start_);
  return result;
}

}  // namespace

Status RunSolverLearner(const Config& cfg, const LearnerFlags& flags) {
  // Destroyed on return: the episode and trajectory readers are drained and deleted before
  // the node (common/dds/reader_set.h explains why that no longer blocks with live actors).
  auto learner = std::make_unique<Learner>(cfg, flags);
  SSC_RETURN_IF_ERROR(learner->Init());
  Status result = learner->Run();
  // The final checkpoint and metrics are written. Deleting the readers can still block in
  // Cyclone when many actors refill them during the drain (a race the drain narrows but cannot
  // close), so the teardown gets a bounded time.
  TeardownWatchdog watchdog(/*seconds=*/5.0, /*exit_code=*/result.ok() ? 0 : 2, "solver_learner DDS teardown");
  learner.reset();
  return result;
}

}  // namespace ssc::solver
