#include "actor/actor.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "actor/goal_source.h"
#include "actor/policy.h"
#include "actor/unroll.h"
#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/rng.h"
#include "common/base/run_dir.h"
#include "common/base/shutdown.h"
#include "common/dds/dds.h"
#include "common/rl/stats.h"
#include "env/env.h"

namespace ssc::actor {
namespace {

// Bookkeeping of the episode running in one environment.
struct Episode {
  bool eval = false;
  GoalSourceKind source = GoalSourceKind::kRandom;
  int64_t setter_version = -1;
  float feasibility = 0.5f;
  float episode_return = 0.0f;
  std::vector<uint8_t> first_observation;
  std::vector<float> conditioning;
  std::vector<float> goal;
  std::vector<float> achieved;
};

struct Slot {
  std::unique_ptr<env::Env> env;
  Rng rng;  // episode seeds, f, eval coin, goals
  UnrollBuffer unroll;
  Episode episode;
};

class Actor {
 public:
  Actor(const Config& cfg, uint32_t id) : cfg_(cfg), id_(id) {}
  Status Init();
  Status Run();

 private:
  void StartEpisode(Slot& s, int t);
  Status FinishEpisode(Slot& s);
  Status PublishUnroll(Slot& s, int k);
  // Applies the newest solver parameters if a newer snapshot arrived. With wait_s > 0 blocks up
  // to wait_s for one (start-up only).
  Status PollParameters(double wait_s);
  Status WaitForFirstParameters();
  void Report(bool final);

  const Config& cfg_;
  const uint32_t id_;
  ProcessContext proc_;
  int num_envs_ = 0, unroll_length_ = 0;
  int64_t max_frames_ = 0;
  double eval_fraction_ = 0.0;
  env::EnvSpec spec_;
  std::unique_ptr<GoalSource> goal_source_;
  std::unique_ptr<SolverPolicy> policy_;
  Rng action_rng_;

  // Declared after everything the DDS objects may reference; destroyed first.
  std::unique_ptr<dds::Node> node_;
  std::optional<dds::TopicWriter<dds::Trajectory>> traj_writer_;
  std::optional<dds::TopicWriter<dds::EpisodeResult>> episode_writer_;
  std::optional<dds::TopicReader<dds::Parameters>> params_reader_;
  std::optional<dds::TopicWriter<dds::StatusMessage>> status_writer_;

  std::vector<Slot> slots_;
  // Batched inference buffers.
  std::vector<uint8_t> obs_batch_;
  std::vector<float> goal_batch_, state_, logits_, values_;
  std::vector<uint8_t> start_batch_;

  int64_t policy_version_ = -1;
  uint64_t learner_run_id_ = 0;
  int64_t param_updates_ = 0;
  uint64_t traj_sequence_ = 0, episode_sequence_ = 0;
  int64_t frames_ = 0, episodes_ = 0;
  uint64_t traj_drops_ = 0, episode_drops_ = 0;
  double inference_s_ = 0.0, publish_s_ = 0.0;
  double ack_timeout_s_ = 1.0;
  int max_unacked_unrolls_ = 2, unacked_unrolls_ = 0;

  // Reporting.
  double start_s_ = 0.0, last_report_s_ = 0.0, report_interval_s_ = 5.0;
  rl::RateMeter fps_meter_;
  rl::EpisodeTally tally_;        // since the last report
  rl::EpisodeTally tally_total_;  // whole run
};

Status Actor::Init() {
  num_envs_ = static_cast<int>(cfg_.Int("actor.num_envs"));
  unroll_length_ = static_cast<int>(cfg_.Int("actor.unroll_length"));
  max_frames_ = cfg_.Int("actor.max_frames");
  eval_fraction_ = cfg_.Float("actor.eval_fraction");
  report_interval_s_ = cfg_.Float("metrics.report_interval_s");
  max_unacked_unrolls_ = static_cast<int>(cfg_.Int("actor.max_unacked_unrolls"));
  if (max_unacked_unrolls_ < 1) return InvalidArgument("actor.max_unacked_unrolls must be >= 1");
  if (num_envs_ < 1 || num_envs_ > 4096) return InvalidArgument("actor.num_envs must be in [1, 4096], got " + std::to_string(num_envs_));
  if (unroll_length_ < 1 || unroll_length_ > 10000) return InvalidArgument("actor.unroll_length must be in [1, 10000], got " + std::to_string(unroll_length_));
  if (eval_fraction_ < 0.0 || eval_fraction_ > 1.0) return InvalidArgument("actor.eval_fraction must be in [0, 1]");
  if (max_frames_ < 0) return InvalidArgument("actor.max_frames must be >= 0");
  if (report_interval_s_ <= 0.0) return InvalidArgument("metrics.report_interval_s must be > 0");

  SSC_ASSIGN_OR_RETURN(proc_, StartProcess(cfg_, "actor_" + std::to_string(id_)));
  SSC_ASSIGN_OR_RETURN(node_, dds::Node::Create(cfg_, "actor", id_,
                                                {/*xml_copy_path=*/proc_.run_dir.path() + "/cyclonedds.actor_" +
                                                 std::to_string(id_) + ".xml"}));
  const uint64_t run_id = node_->run_id();
  const uint64_t base_seed = DeriveSeed(static_cast<uint64_t>(cfg_.Int("experiment.seed")) ^ run_id, id_);
  action_rng_.Seed(DeriveSeed(base_seed, 0xAC7104));

  const std::string env_name = cfg_.Str("env.name");
  const auto env_params = cfg_.Map("env.params");
  for (int k = 0; k < num_envs_; ++k) {
    SSC_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> e, env::MakeEnv(env_name, env_params));
    if (k == 0) spec_ = e->spec();
    slots_.push_back(Slot{std::move(e), Rng(DeriveSeed(base_seed, static_cast<uint64_t>(k) + 1)), UnrollBuffer({.unroll_length = 1, .height = 1, .width = 1, .channels = 1, .num_actions = 1}), {}});
  }
  SSC_ASSIGN_OR_RETURN(policy_, SolverPolicy::Create(cfg_, spec_, num_envs_, DeriveSeed(base_seed, 0x5EED)));
  const TrajectoryShape ushape{.unroll_length = unroll_length_, .height = spec_.height, .width = spec_.width,
                               .channels = spec_.channels, .num_actions = spec_.num_actions,
                               .goal_dim = spec_.goal.dim, .state_size = policy_->state_size()};
  slots_[0].env->Reset(0);
  SSC_ASSIGN_OR_RETURN(goal_source_, MakeGoalSource(cfg_.Str("actor.goal_source"), *slots_[0].env));

  SSC_ASSIGN_OR_RETURN(auto tw, node_->TrajectoryWriter());
  traj_writer_.emplace(std::move(tw));
  SSC_ASSIGN_OR_RETURN(auto ew, node_->EpisodeResultWriter());
  episode_writer_.emplace(std::move(ew));
  SSC_ASSIGN_OR_RETURN(auto pr, node_->ParametersReader(dds::ParamsTopic::kSolver, policy_->layout_hash(),
                                                        policy_->num_params()));
  params_reader_.emplace(std::move(pr));
  SSC_ASSIGN_OR_RETURN(auto sw, node_->StatusWriter());
  status_writer_.emplace(std::move(sw));

  const size_t K = static_cast<size_t>(num_envs_);
  obs_batch_.resize(K * static_cast<size_t>(spec_.obs_size()));
  goal_batch_.resize(K * static_cast<size_t>(spec_.goal.dim));
  start_batch_.resize(K);
  state_.assign(K * static_cast<size_t>(policy_->state_size()), 0.0f);
  logits_.resize(K * static_cast<size_t>(spec_.num_actions));
  values_.resize(K);
  for (Slot& s : slots_) {
    s.unroll = UnrollBuffer(ushape);
    s.episode.first_observation.resize(static_cast<size_t>(spec_.obs_size()));
    s.episode.conditioning.resize(env::kConditioningSize);
    s.episode.goal.resize(static_cast<size_t>(spec_.goal.dim));
    s.episode.achieved.resize(static_cast<size_t>(spec_.goal.dim));
  }
  log::Info("actor {} run {:016x}: {} x {} ({}x{}x{}, {} actions, goal dim {}), goal source {}, unroll {}", id_,
            run_id, num_envs_, spec_.name, spec_.height, spec_.width, spec_.channels, spec_.num_actions,
            spec_.goal.dim, GoalSourceName(goal_source_->kind()), unroll_length_);
  return Status::Ok();
}

void Actor::StartEpisode(Slot& s, int t) {
  s.env->Reset(s.rng.Next());
  Episode& ep = s.episode;
  // f ~ U(0,1) kept away from exactly 0 and 1 (logit(f) must stay finite for the setter).
  ep.feasibility = static_cast<float>(1e-6 + (1.0 - 2e-6) * s.rng.Uniform());
  ep.eval = eval_fraction_ > 0.0 && s.rng.Uniform() < eval_fraction_;
  ep.episode_return = 0.0f;
  s.env->FirstObservation(ep.first_observation);
  s.env->ConditioningObservation(ep.conditioning);
  if (ep.eval) {
    s.env->SampleEvalGoal(s.rng, ep.goal);
    ep.source = goal_source_->kind();
    ep.setter_version = -1;
  } else {
    const EpisodeContext ctx{*s.env, ep.feasibility, ep.first_observation, ep.conditioning};
    goal_source_->Sample(ctx, s.rng, ep.goal);
    ep.source = goal_source_->kind();
    ep.setter_version = goal_source_->version();
  }
  s.env->SetGoal(ep.goal);
  s.env->Observe(s.unroll.ObsSlot(t));
  std::copy(ep.goal.begin(), ep.goal.end(), s.unroll.GoalSlot(t).begin());
  s.unroll.SetEpisodeStart(t, true);
}

Status Actor::FinishEpisode(Slot& s) {
  Episode& ep = s.episode;
  const bool has_achieved = s.env->AchievedGoal(ep.achieved);
  const bool success = s.env->success();
  tally_.Add(ep.eval ? "eval" : GoalSourceName(ep.source), ep.episode_return, success);
  tally_total_.Add(ep.eval ? "eval" : GoalSourceName(ep.source), ep.episode_return, success);
  ++episodes_;

  dds::EpisodeResult m{};
  m.actor_id = id_;
  m.run_id = node_->run_id();
  m.sequence = episode_sequence_++;
  m.schema = dds::kSchemaVersion;
  m.obs_height = static_cast<uint16_t>(spec_.height);
  m.obs_width = static_cast<uint16_t>(spec_.width);
  m.obs_channels = static_cast<uint16_t>(spec_.channels);
  dds::Borrow(m.first_observation, ep.first_observation);
  dds::Borrow(m.conditioning, ep.conditioning);
  dds::Borrow(m.goal, ep.goal);
  m.feasibility = ep.feasibility;
  m.reward = ep.episode_return;
  m.has_achieved_goal = has_achieved;
  if (has_achieved) dds::Borrow(m.achieved_goal, ep.achieved);
  m.setter_version = ep.setter_version;
  m.solver_version = policy_version_;
  m.episode_length = static_cast<uint32_t>(s.env->steps());
  m.goal_source = static_cast<uint8_t>(ep.source);
  m.eval = ep.eval;
  const Status st = episode_writer_->Write(m);
  if (!st.ok()) {
    ++episode_drops_;
    if (st.code() != StatusCode::kUnavailable) return st;
  }
  return Status::Ok();
}

Status Actor::PublishUnroll(Slot& s, int k) {
  const UnrollBuffer& u = s.unroll;
  const dds::Trajectory m =
      dds::TrajectorySample(u.view(), {id_, static_cast<uint16_t>(k), node_->run_id(), traj_sequence_++});
  // The observations go out from the unroll's own buffer, not a serialized copy.
  const Status st = traj_writer_->WriteShared(m, u.observations_owner(), u.room_before(), u.room_after());
  if (!st.ok()) {
    ++traj_drops_;  // backpressure timeout: counted, the actor keeps going
    if (st.code() != StatusCode::kUnavailable) return st;
  }
  return Status::Ok();
}

Status Actor::PollParameters(double wait_s) {
  std::optional<dds::Loaned<dds::Parameters>> newest;
  if (wait_s > 0.0) {
    std::vector<dds::Loaned<dds::Parameters>> got;
    SSC_ASSIGN_OR_RETURN(int n, params_reader_->Take(got, 16, wait_s));
    if (n > 0) newest.emplace(got.back());
  } else {
    SSC_ASSIGN_OR_RETURN(newest, params_reader_->TakeNewest());
  }
  if (!newest) return Status::Ok();
  const dds::Parameters& p = newest->get();
  if (p.learner_run_id == learner_run_id_ && p.version <= policy_version_) return Status::Ok();
  const Status st = policy_->Load(dds::AsSpan(p.blob), p.layout_hash);
  if (!st.ok()) {
    log::Warn("ignoring solver parameters version {}: {}", p.version, st.message());
    return Status::Ok();
  }
  if (p.learner_run_id != learner_run_id_) {
    log::Info("solver parameters from learner run {:016x}, version {}", p.learner_run_id, p.version);
  }
  learner_run_id_ = p.learner_run_id;
  policy_version_ = p.version;
  ++param_updates_;
  return Status::Ok();
}

Status Actor::WaitForFirstParameters() {
  const double report_s = std::max(0.1, cfg_.Float("actor.param_wait_report_s"));
  const double t0 = MonotonicSeconds();
  while (policy_version_ < 0 && !Shutdown::Requested()) {
    const Status st = PollParameters(report_s);
    if (st.code() == StatusCode::kCancelled) return Status::Ok();
    SSC_RETURN_IF_ERROR(st);
    if (policy_version_ < 0) {
      log::Info("waiting for solver_learner ({:.0f} s, no solver parameters yet)", MonotonicSeconds() - t0);
      (void)node_->PublishStatus(*status_writer_, JsonObject().Add("waiting_for_params", true).Str());
    }
  }
  if (policy_version_ >= 0) log::Info("received solver parameters version {} after {:.1f} s", policy_version_, MonotonicSeconds() - t0);
  return Status::Ok();
}

void Actor::Report(bool final) {
  const double now = MonotonicSeconds();
  const double fps = fps_meter_.Take(frames_, now);
  JsonObject m;
  // Seconds since start at full precision ("t", unix seconds, is printed with 6 digits).
  m.Add("elapsed_s", now - start_s_)
      .Add("frames", frames_)
      .Add("fps", fps)
      .Add("episodes", episodes_)
      .Add("policy_version", policy_version_)
      .Add("param_updates", param_updates_)
      .Add("trajectories", static_cast<int64_t>(traj_sequence_))
      .Add("dropped_trajectories", static_cast<int64_t>(traj_drops_))
      .Add("dropped_episodes", static_cast<int64_t>(episode_drops_))
      .Add("inference_fraction", inference_s_ / std::max(1e-9, now - start_s_))
      .Add("publish_fraction", publish_s_ / std::max(1e-9, now - start_s_))
      .Add("episode", tally_.Json())
      .Add("rejected", node_->rejects().ToJson());
  for (const char* cat : {"random", "oracle", "setter", "desired", "goal_gan", "eval"}) {
    const double sr = tally_.success_rate(cat);
    if (sr >= 0.0) m.Add(std::string("success_") + cat, sr);
  }
  if (final) m.Add("final", true).Add("episode_total", tally_total_.Json());
  proc_.metrics.Write(m);
  std::string succ;
  for (const char* cat : {"random", "oracle", "setter", "desired", "goal_gan", "eval"}) {
    const double sr = tally_.success_rate(cat);
    if (sr >= 0.0) succ += fmt::format(" {}={:.2f}", cat, sr);
  }
  log::Info("frames {} ({:.0f}/s) episodes {} version {} success{}{}", frames_, fps, episodes_, policy_version_,
            succ.empty() ? " -" : succ, traj_drops_ ? fmt::format(" dropped {}", traj_drops_) : "");
  (void)node_->PublishStatus(*status_writer_, m.Str());
  tally_.Reset();
  last_report_s_ = now;
}

Status Actor::Run() {
  if (cfg_.Bool("actor.wait_for_params")) {
    SSC_RETURN_IF_ERROR(WaitForFirstParameters());
  } else {
    log::Info("acting with own initial parameters (version -1) until the learner publishes");
  }
  start_s_ = last_report_s_ = MonotonicSeconds();
  fps_meter_ = rl::RateMeter(start_s_);
  const int K = num_envs_, O = spec_.obs_size(), G = spec_.goal.dim, A = spec_.num_actions;
  const int S = policy_->state_size();
  for (Slot& s : slots_) StartEpisode(s, 0);
  for (Slot& s : slots_) s.unroll.policy_version = policy_version_;

  while (!Shutdown::Requested() && (max_frames_ == 0 || frames_ < max_frames_)) {
    for (int t = 0; t < unroll_length_; ++t) {
      for (int k = 0; k < K; ++k) {
        UnrollBuffer& u = slots_[static_cast<size_t>(k)].unroll;
        std::copy_n(u.ObsSlot(t).data(), O, obs_batch_.data() + static_cast<size_t>(k) * O);
        std::copy_n(u.GoalSlot(t).data(), G, goal_batch_.data() + static_cast<size_t>(k) * G);
        start_batch_[static_cast<size_t>(k)] = u.episode_start()[static_cast<size_t>(t)];
      }
      const double t0 = MonotonicSeconds();
      policy_->Step(obs_batch_, goal_batch_, start_batch_, state_, logits_, values_);
      inference_s_ += MonotonicSeconds() - t0;
      for (int k = 0; k < K; ++k) {
        Slot& s = slots_[static_cast<size_t>(k)];
        const std::span<const float> lg(logits_.data() + static_cast<size_t>(k) * A, static_cast<size_t>(A));
        // Sample from softmax(logits).
        const float mx = *std::max_element(lg.begin(), lg.end());
        double total = 0.0;
        for (float x : lg) total += std::exp(static_cast<double>(x - mx));
        double u01 = action_rng_.Uniform() * total;
        int action = A - 1;
        for (int a = 0; a < A; ++a) {
          u01 -= std::exp(static_cast<double>(lg[static_cast<size_t>(a)] - mx));
          if (u01 < 0.0) {
            action = a;
            break;
          }
        }
        const env::StepResult r = s.env->Step(action);
        ++frames_;
        s.episode.episode_return += r.reward;
        s.unroll.RecordStep(action, r.reward, r.done ? 0.0f : 1.0f, lg);
        if (r.done) {
          SSC_RETURN_IF_ERROR(FinishEpisode(s));
          StartEpisode(s, t + 1);
        } else {
          s.env->Observe(s.unroll.ObsSlot(t + 1));
          std::copy(s.episode.goal.begin(), s.episode.goal.end(), s.unroll.GoalSlot(t + 1).begin());
          s.unroll.SetEpisodeStart(t + 1, false);
        }
      }
    }
    const double t0 = MonotonicSeconds();
    for (int k = 0; k < K; ++k) {
      Slot& s = slots_[static_cast<size_t>(k)];
      SSC_RETURN_IF_ERROR(PublishUnroll(s, k));
      s.unroll.StartNext(std::span<const float>(state_.data() + static_cast<size_t>(k) * S, static_cast<size_t>(S)));
    }
    // Bound the trajectories in flight to what the learner's reader holds: without this, a
    // fast actor fills the writer history cache (up to WhcHigh bytes, thousands of small
    // unrolls) and the policy lag grows without bound. A timeout just means the learner is
    // slow or gone: keep acting.
    if (++unacked_unrolls_ >= max_unacked_unrolls_) {
      if (traj_writer_->MatchedReaders() > 0) (void)traj_writer_->WaitForAcks(ack_timeout_s_);
      unacked_unrolls_ = 0;
    }
    publish_s_ += MonotonicSeconds() - t0;
    // Between unrolls: newest solver parameters (non-blocking), then the goal source's hook.
    const Status st = PollParameters(0.0);
    if (!st.ok() && st.code() != StatusCode::kCancelled) return st;
    goal_source_->OnUnrollBoundary();
    for (Slot& s : slots_) s.unroll.policy_version = policy_version_;
    if (MonotonicSeconds() - last_report_s_ >= report_interval_s_) Report(false);
  }
  Report(true);
  log::Info("actor {} stopping after {} frames, {} episodes", id_, frames_, episodes_);
  (void)traj_writer_->WaitForAcks(2.0);
  return Status::Ok();
}

}  // namespace

Status RunActor(const Config& cfg, uint32_t actor_id) {
  Actor actor(cfg, actor_id);
  SSC_RETURN_IF_ERROR(actor.Init());
  return actor.Run();
}

}  // namespace ssc::actor
