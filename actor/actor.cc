#include "actor/actor.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "actor/goal_source.h"
#include "actor/policy.h"
#include "actor/unroll.h"
#include "common/base/json.h"
#include "common/base/log.h"
#include "common/base/registry.h"
#include "common/base/rng.h"
#include "common/dds/dds.h"
#include "common/models/setter_net.h"
#include "common/nn/nn.h"
#include "common/process/process.h"
#include "common/process/priority.h"
#include "common/base/meters.h"
#include "env/env.h"

namespace ssc::actor {
namespace {

// Bookkeeping of the episode running in one environment.
struct Episode {
  dds::GoalSource source = dds::kGoalUniform;
  int64_t setter_version = -1;
  uint64_t goal_id = 0;  // GoalSource::goal_id
  float feasibility = 0.5f;
  float episode_return = 0.0f;
  std::vector<uint8_t> first_observation;
  std::vector<float> conditioning;
  std::vector<float> goal;
  std::vector<float> achieved;
  std::vector<float> desired;  // a sample of this episode's desired distribution
  std::optional<bool> goal_valid;  // could an expert achieve the goal (nullopt: the env cannot tell)
};

// One environment. Eval slots (actor.eval_envs) run only the fixed eval distribution with the
// same policy and batched inference; their unrolls are never published, so no eval step ever
// reaches a learner's loss, and their episode results carry goal source "eval".
struct Slot {
  std::unique_ptr<env::Env> env;
  Rng rng;  // episode seeds, f, goals
  UnrollBuffer unroll;
  Episode episode;
  bool eval = false;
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
  // Flow control: returns once the learner's credits let the next round be published (or at
  // shutdown), applying parameters and reporting meanwhile.
  Status WaitForCredits();
  Status TakeCredits(double timeout_s);
  void Report(bool final);

  const Config& cfg_;
  const uint32_t id_;
  std::unique_ptr<process::Runtime> rt_;  // first: its DDS node outlives the readers/writers below
  ActorOptions options_;
  env::EnvSpec spec_;
  std::unique_ptr<GoalSource> goal_source_;
  std::unique_ptr<SolverPolicy> policy_;
  process::ParamLoader load_policy_;
  Rng action_rng_;

  std::optional<dds::TopicWriter<dds::Trajectory>> traj_writer_;
  std::optional<dds::TopicWriter<dds::EpisodeResult>> episode_writer_;
  std::optional<process::ParamSubscriber> solver_params_;
  std::optional<dds::TopicReader<dds::Credits>> credits_reader_;  // actor.wait_for_credits
  std::optional<dds::CreditGate> gate_;
  std::vector<dds::Loaned<dds::Credits>> credits_got_;

  std::vector<Slot> slots_;  // options_.num_envs training slots, then options_.eval_envs eval slots
  // Batched inference buffers.
  std::vector<uint8_t> obs_batch_;
  std::vector<float> goal_batch_, state_, logits_, values_;
  std::vector<uint8_t> start_batch_;

  uint64_t traj_sequence_ = 0, episode_sequence_ = 0;
  int64_t frames_ = 0, episodes_ = 0;
  uint64_t traj_drops_ = 0, episode_drops_ = 0;
  double inference_s_ = 0.0, publish_s_ = 0.0;
  double credit_wait_s_ = 0.0;  // waiting for credits, in total
  int nice_ = 0;                // the nice value in force (actor.nice)
  int64_t credit_waits_ = 0;    // rounds that had to wait
  bool waiting_for_credits_ = false;

  // Reporting.
  double start_s_ = 0.0;
  process::Cadence report_;
  RateMeter fps_meter_;
  process::SuccessBySource tally_;        // since the last report
  // Training goals an expert could achieve, by goal source, since the last report (envs that
  // can tell): the fraction of setter goals that are valid.
  std::map<dds::GoalSource, std::pair<int64_t, int64_t>> valid_goals_;  // source -> (valid, judged)
  // Env steps of the training episodes that ended since the last report, by goal source: on
  // invalid goals and on all judged goals. An invalid goal always runs to the step limit, so this
  // share of the solver's frames is larger than the share of invalid goals (a calibrated setter
  // asks for goals the solver fails on).
  std::map<dds::GoalSource, std::pair<int64_t, int64_t>> invalid_frames_;  // source -> (invalid, judged)
  process::SuccessBySource tally_total_;  // whole run
};

Status Actor::Init() {
  // Before the process joins DDS: a bad goal source name is a config error.
  SSC_ASSIGN_OR_RETURN(options_, ActorOptions::FromConfig(cfg_));
  report_ = process::Cadence(cfg_.Float("metrics.report_interval_s"));
  // Before the DDS node starts its threads, which inherit it.
  Result<int> nice = process::NiceAtLeast(options_.nice);
  if (!nice.ok()) return Status(nice.status().code(), "actor.nice: " + nice.status().message());
  nice_ = *nice;

  SSC_ASSIGN_OR_RETURN(rt_, process::Runtime::Start(cfg_, "actor", id_, /*indexed=*/true));
  const uint64_t base_seed = rt_->Seed(id_, /*per_run=*/true);
  action_rng_.Seed(DeriveSeed(base_seed, 0xAC7104));

  const std::string env_name = cfg_.Str("env.name");
  const auto env_params = cfg_.Map("env.params");
  for (int k = 0; k < options_.num_envs + options_.eval_envs; ++k) {
    SSC_ASSIGN_OR_RETURN(std::unique_ptr<env::Env> e, env::MakeEnv(env_name, env_params));
    if (k == 0) spec_ = e->spec();
    slots_.push_back(Slot{std::move(e), Rng(DeriveSeed(base_seed, static_cast<uint64_t>(k) + 1)),
                          UnrollBuffer({.unroll_length = 1, .height = 1, .width = 1, .channels = 1, .num_actions = 1}),
                          {}, /*eval=*/k >= options_.num_envs});
  }
  nn::SetNumThreads(options_.threads);
  SSC_ASSIGN_OR_RETURN(policy_, SolverPolicy::Create(cfg_, spec_, options_.num_envs + options_.eval_envs,
                                                     DeriveSeed(base_seed, 0x5EED)));
  load_policy_ = [this](std::span<const float> blob, uint64_t hash) { return policy_->Load(blob, hash); };
  const TrajectoryShape ushape{.unroll_length = options_.unroll_length, .height = spec_.height, .width = spec_.width,
                               .channels = spec_.channels, .num_actions = spec_.num_actions,
                               .goal_dim = spec_.goal.dim, .state_size = policy_->state_size()};
  slots_[0].env->Reset(0);
  SSC_ASSIGN_OR_RETURN(goal_source_, MakeGoalSource(options_.goal_source, *slots_[0].env, {&cfg_, rt_.get()}));

  dds::Node& node = rt_->node();
  // Under flow control the writer never waits for a reader (a stuck one costs nothing); without,
  // readers' backpressure is what bounds the actor.
  SSC_ASSIGN_OR_RETURN(auto tw, node.TrajectoryWriter(options_.wait_for_credits ? dds::WriterHistory::kKeepLastQueue
                                                                                : dds::WriterHistory::kProfile));
  traj_writer_.emplace(std::move(tw));
  SSC_ASSIGN_OR_RETURN(auto ew, node.EpisodeResultWriter());
  episode_writer_.emplace(std::move(ew));
  SSC_ASSIGN_OR_RETURN(auto sp, process::ParamSubscriber::Create(*rt_, dds::ParamsTopic::kSolver, "solver",
                                                                 policy_->layout_hash(), policy_->num_params(), "solver"));
  solver_params_.emplace(std::move(sp));
  if (options_.wait_for_credits) {
    // The writer keeps the last transport.trajectory_queue trajectories (qos_profiles.h): a
    // round must fit, or the learner could lose one before it is acknowledged.
    const int64_t depth = cfg_.Int("transport.trajectory_queue");
    if (depth < options_.num_envs) {
      return InvalidArgument(fmt::format("transport.trajectory_queue ({}) must be >= actor.num_envs ({}): one round of "
                                         "unrolls must fit the trajectory writer's history",
                                         depth, options_.num_envs));
    }
    SSC_ASSIGN_OR_RETURN(auto cr, node.CreditsReader());
    credits_reader_.emplace(std::move(cr));
    gate_.emplace(id_, rt_->run_id(), options_.num_envs, static_cast<int>(depth), options_.credit_retry_s);
  }

  const size_t K = slots_.size();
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
    s.episode.desired.resize(static_cast<size_t>(spec_.goal.dim));
  }
  log::Info("actor {} run {:016x}: {} + {} eval x {} ({}x{}x{}, {} actions, goal dim {}), goal source {}, unroll {}, "
            "nice {}",
            id_, rt_->run_id(), options_.num_envs, options_.eval_envs, spec_.name, spec_.height, spec_.width,
            spec_.channels, spec_.num_actions, spec_.goal.dim, dds::GoalSourceName(goal_source_->kind()),
            options_.unroll_length, nice_);
  return Status::Ok();
}

void Actor::StartEpisode(Slot& s, int t) {
  s.env->Reset(s.rng.Next());
  Episode& ep = s.episode;
  ep.feasibility = models::SampleFeasibility(s.rng, options_.feasibility_power);
  ep.episode_return = 0.0f;
  s.env->FirstObservation(ep.first_observation);
  s.env->ConditioningObservation(ep.conditioning);
  s.env->SampleDesiredGoal(s.rng, ep.desired);
  if (s.eval) {
    s.env->SampleEvalGoal(s.rng, ep.goal);
    ep.source = dds::kGoalEval;
    ep.setter_version = -1;
    ep.goal_id = 0;
  } else {
    const EpisodeContext ctx{*s.env, ep.feasibility, ep.first_observation, ep.conditioning};
    goal_source_->Sample(ctx, s.rng, ep.goal);
    ep.source = goal_source_->kind();
    ep.setter_version = goal_source_->version();
    ep.goal_id = goal_source_->goal_id();
  }
  s.env->SetGoal(ep.goal);
  ep.goal_valid = s.eval ? std::nullopt : s.env->IsValidGoal(ep.goal);
  if (ep.goal_valid) {
    auto& [valid, judged] = valid_goals_[ep.source];
    valid += *ep.goal_valid ? 1 : 0;
    ++judged;
  }
  s.env->Observe(s.unroll.ObsSlot(t));
  std::copy(ep.goal.begin(), ep.goal.end(), s.unroll.GoalSlot(t).begin());
  s.unroll.SetEpisodeStart(t, true);
}

Status Actor::FinishEpisode(Slot& s) {
  Episode& ep = s.episode;
  const bool has_achieved = s.env->AchievedGoal(ep.achieved);
  const bool success = s.env->success();
  tally_.Add(ep.source, ep.episode_return, success);
  tally_total_.Add(ep.source, ep.episode_return, success);
  ++episodes_;
  if (ep.goal_valid) {
    auto& [invalid, judged] = invalid_frames_[ep.source];
    invalid += *ep.goal_valid ? 0 : s.env->steps();
    judged += s.env->steps();
  }
  if (!s.eval) goal_source_->OnEpisodeEnd({ep.goal, ep.feasibility, success, has_achieved, ep.achieved, ep.goal_id});

  dds::EpisodeResult m{};
  m.actor_id = id_;
  m.run_id = rt_->run_id();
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
  dds::Borrow(m.desired_goal, ep.desired);
  m.setter_version = ep.setter_version;
  m.solver_version = solver_params_->version();
  m.episode_length = static_cast<uint32_t>(s.env->steps());
  m.goal_source = ep.source;
  m.goal_id = ep.goal_id;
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
      dds::TrajectorySample(u.view(), {id_, static_cast<uint16_t>(k), rt_->run_id(), traj_sequence_++});
  // The observations go out from the unroll's own buffer, not a serialized copy.
  const Status st = traj_writer_->WriteShared(m, u.observations_owner(), u.room_before(), u.room_after());
  if (!st.ok()) {
    ++traj_drops_;  // backpressure timeout: counted, the actor keeps going
    if (st.code() != StatusCode::kUnavailable) return st;
  }
  return Status::Ok();
}

Status Actor::TakeCredits(double timeout_s) {
  credits_got_.clear();
  Result<int> n = credits_reader_->Take(credits_got_, 64, timeout_s);
  if (!n.ok()) return n.status().code() == StatusCode::kCancelled ? Status::Ok() : n.status();
  const double now = MonotonicSeconds();
  for (const auto& c : credits_got_) {
    const uint64_t before = gate_->learner_run_id();
    gate_->OnCredits(c.get(), traj_sequence_, now);
    if (gate_->learner_run_id() != before) {
      log::Info("solver_learner run {:016x} at update {}: writing one round to join", gate_->learner_run_id(),
                gate_->learner_version());
    }
  }
  credits_got_.clear();  // returns the loans
  return Status::Ok();
}

Status Actor::WaitForCredits() {
  if (!gate_) return Status::Ok();
  SSC_RETURN_IF_ERROR(TakeCredits(0.0));
  if (gate_->MayStartRound(traj_sequence_)) return Status::Ok();
  const double t0 = MonotonicSeconds();
  const double report_s = std::max(0.1, options_.param_wait_report_s);
  double next_report = t0 + report_s;
  bool reported = false;
  ++credit_waits_;
  waiting_for_credits_ = true;
  while (!process::Runtime::StopRequested()) {
    SSC_RETURN_IF_ERROR(TakeCredits(0.05));
    const double now = MonotonicSeconds();
    gate_->Tick(traj_sequence_, now);
    if (gate_->MayStartRound(traj_sequence_)) break;
    // Parameters keep coming while the envs are paused: the round starts with the newest.
    if (Result<bool> got = solver_params_->Poll(0.0, load_policy_);
        !got.ok() && got.status().code() != StatusCode::kCancelled) {
      return got.status();
    }
    if (now >= next_report) {
      log::Info("waiting for learner credits ({:.0f} s): next trajectory {}, limit {}, {}", now - t0, traj_sequence_,
                gate_->limit(),
                gate_->has_learner() ? fmt::format("last heard of learner run {:016x}", gate_->learner_run_id())
                                     : std::string("no learner yet"));
      next_report = now + report_s;
      reported = true;
    }
    // Metrics and status go on while waiting (frames/s 0, "waiting_for": "learner credits").
    if (report_.Due(now)) Report(false);
  }
  waiting_for_credits_ = false;
  const double waited = MonotonicSeconds() - t0;
  credit_wait_s_ += waited;
  if (reported && !process::Runtime::StopRequested()) log::Info("learner credits again after {:.1f} s", waited);
  return Status::Ok();
}

void Actor::Report(bool final) {
  const double now = MonotonicSeconds();
  report_.Mark(now);
  const double fps = fps_meter_.Take(frames_, now);
  const double elapsed = std::max(1e-9, now - start_s_);
  JsonObject m;
  // Seconds since start at full precision ("t", unix seconds, is printed with 6 digits).
  m.Add("elapsed_s", now - start_s_)
      .Add("frames", frames_)
      .Add("fps", fps)
      .Add("episodes", episodes_)
      .Add("policy_version", solver_params_->version())
      .Add("param_updates", solver_params_->applied())
      .Add("setter_version", goal_source_->version())
      .Add("trajectories", static_cast<int64_t>(traj_sequence_))
      .Add("dropped_trajectories", static_cast<int64_t>(traj_drops_))
      .Add("dropped_episodes", static_cast<int64_t>(episode_drops_))
      .Add("waiting_for", waiting_for_credits_ ? "learner credits" : "")
      .Add("credit_wait_s", credit_wait_s_)
      .Add("credit_waits", credit_waits_)
      .Add("inference_fraction", inference_s_ / elapsed)
      .Add("publish_fraction", publish_s_ / elapsed);
  tally_.AddTo(m);
  // Per goal source: first / second of each count pair, as JSON and as progress text.
  const auto fractions = [](const std::map<dds::GoalSource, std::pair<int64_t, int64_t>>& counts,
                            std::string& text) {
    JsonObject json;
    for (const auto& [source, c] : counts) {
      const double f = static_cast<double>(c.first) / static_cast<double>(std::max<int64_t>(1, c.second));
      json.Add(dds::GoalSourceName(source), f);
      text += fmt::format(" {}={:.2f}", dds::GoalSourceName(source), f);
    }
    return json;
  };
  std::string valid_text, invalid_frames_text;
  m.Add("valid_goal_fraction", fractions(valid_goals_, valid_text));
  m.Add("invalid_goal_frame_fraction", fractions(invalid_frames_, invalid_frames_text));
  const std::string source_text = goal_source_->Report(m);
  if (final) m.Add("final", true).Add("episode_total", tally_total_.tally().Json());
  log::Info("frames {} ({:.0f}/s) episodes {} version {} setter {} success{}{}{}{}{}", frames_, fps, episodes_,
            solver_params_->version(), goal_source_->version(), tally_.ProgressText(),
            valid_text.empty() ? "" : " valid goals" + valid_text,
            invalid_frames_text.empty() ? "" : " frames on invalid goals" + invalid_frames_text,
            source_text.empty() ? "" : " " + source_text,
            traj_drops_ ? fmt::format(" dropped {}", traj_drops_) : "");
  valid_goals_.clear();
  invalid_frames_.clear();
  rt_->SetVitals({.frames_per_s = fps, .version = solver_params_->version()});
  rt_->Report(std::move(m));
  tally_.Reset();
}

Status Actor::Run() {
  if (options_.wait_for_params) {
    SSC_RETURN_IF_ERROR(solver_params_->WaitForFirst(*rt_, options_.param_wait_report_s, load_policy_));
    SSC_RETURN_IF_ERROR(goal_source_->WaitUntilReady(options_.param_wait_report_s));
  } else {
    log::Info("acting with own initial parameters (version -1) until the learner publishes");
  }
  start_s_ = MonotonicSeconds();
  report_.Mark(start_s_);
  fps_meter_ = RateMeter(start_s_);
  const int K = static_cast<int>(slots_.size()), O = spec_.obs_size(), G = spec_.goal.dim, A = spec_.num_actions;
  const int S = policy_->state_size();
  // Stopped while waiting: no episode starts, so no goal is drawn from a setter never received.
  if (!process::Runtime::StopRequested())
    for (Slot& s : slots_) StartEpisode(s, 0);
  for (Slot& s : slots_) s.unroll.policy_version = solver_params_->version();

  bool first_round = true;
  while (!process::Runtime::StopRequested() && (options_.max_frames == 0 || frames_ < options_.max_frames)) {
    SSC_RETURN_IF_ERROR(WaitForCredits());
    if (process::Runtime::StopRequested()) break;
    // The round acts with the newest parameters (non-blocking).
    if (Result<bool> got = solver_params_->Poll(0.0, load_policy_);
        !got.ok() && got.status().code() != StatusCode::kCancelled) {
      return got.status();
    }
    for (Slot& s : slots_) s.unroll.policy_version = solver_params_->version();
    if (first_round && gate_) {
      log::Info("first round: policy version {}, learner at update {}", solver_params_->version(),
                gate_->learner_version());
    }
    first_round = false;
    for (int t = 0; t < options_.unroll_length; ++t) {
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
        const int action = SampleAction(lg, action_rng_.Uniform());
        const env::StepResult r = s.env->Step(action);
        ++frames_;
        s.episode.episode_return += r.reward;
        s.unroll.RecordStep(action, r.reward, r.done ? 0.0f : 1.0f, r.truncated, lg);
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
      if (!s.eval) SSC_RETURN_IF_ERROR(PublishUnroll(s, k));
      s.unroll.StartNext(std::span<const float>(state_.data() + static_cast<size_t>(k) * S, static_cast<size_t>(S)));
    }
    publish_s_ += MonotonicSeconds() - t0;
    // Between unrolls: the goal source's hook.
    SSC_RETURN_IF_ERROR(goal_source_->OnUnrollBoundary());
    if (report_.Due(MonotonicSeconds())) Report(false);
  }
  Report(true);
  log::Info("actor {} stopping after {} frames, {} episodes", id_, frames_, episodes_);
  (void)traj_writer_->WaitForAcks(2.0);
  return Status::Ok();
}

}  // namespace

Result<ActorOptions> ActorOptions::FromConfig(const Config& cfg) {
  SSC_ASSIGN_OR_RETURN(ActorOptions o, ActorKeys().Read(cfg));
  // The table cannot list the goal sources (actor_keys.cc says why), so the name is checked here.
  if (FindGoalSource(o.goal_source) == nullptr) {
    return InvalidArgument("actor.goal_source: '" + o.goal_source + "' is not a registered goal source (registered: " +
                           JoinNames(RegisteredGoalSources()) + ")");
  }
  return o;
}

Status RunActor(const Config& cfg, uint32_t actor_id) {
  return process::RunRole(std::make_unique<Actor>(cfg, actor_id), "actor DDS teardown");
}

}  // namespace ssc::actor
