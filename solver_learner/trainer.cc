#include "solver_learner/trainer.h"

#include <algorithm>

#include "common/base/check.h"

namespace ssc::solver {

Result<TrainerOptions> TrainerOptions::FromConfig(const Config& cfg) {
  TrainerOptions o;
  auto positive = [&](const char* key) -> Result<float> {
    const double v = cfg.Float(key);
    if (!(v > 0.0)) return InvalidArgument(std::string(key) + " must be > 0, got " + std::to_string(v));
    return static_cast<float>(v);
  };
  auto non_negative = [&](const char* key) -> Result<float> {
    const double v = cfg.Float(key);
    if (!(v >= 0.0)) return InvalidArgument(std::string(key) + " must be >= 0, got " + std::to_string(v));
    return static_cast<float>(v);
  };
  SSC_ASSIGN_OR_RETURN(o.rmsprop.learning_rate, positive("learner.learning_rate"));
  SSC_ASSIGN_OR_RETURN(o.rmsprop.epsilon, positive("learner.rmsprop_epsilon"));
  o.rmsprop.decay = static_cast<float>(cfg.Float("learner.rmsprop_decay"));
  if (!(o.rmsprop.decay >= 0.f && o.rmsprop.decay < 1.f)) return InvalidArgument("learner.rmsprop_decay must be in [0, 1)");
  o.lr_anneal_updates = cfg.Int("learner.lr_anneal_updates");
  if (o.lr_anneal_updates < 0) return InvalidArgument("learner.lr_anneal_updates must be >= 0");
  o.grad_clip = static_cast<float>(cfg.Float("learner.grad_clip"));
  o.loss.discount = static_cast<float>(cfg.Float("learner.discount"));
  if (!(o.loss.discount >= 0.f && o.loss.discount <= 1.f)) return InvalidArgument("learner.discount must be in [0, 1]");
  SSC_ASSIGN_OR_RETURN(o.loss.baseline_cost, non_negative("learner.baseline_cost"));
  SSC_ASSIGN_OR_RETURN(o.loss.entropy_cost, non_negative("learner.entropy_cost"));
  SSC_ASSIGN_OR_RETURN(float rho_bar, positive("learner.rho_bar"));
  SSC_ASSIGN_OR_RETURN(float c_bar, positive("learner.c_bar"));
  SSC_ASSIGN_OR_RETURN(float pg_rho_bar, positive("learner.pg_rho_bar"));
  o.loss.clip = rl::VTraceClip{rho_bar, c_bar, pg_rho_bar};
  return o;
}

namespace {
// Parameters are initialised once the net has registered all of them, before the optimizer
// sizes its slots.
const nn::ParamStore& Initialized(nn::ParamStore& store, uint64_t seed) {
  store.Initialize(seed);
  return store;
}
}  // namespace

SolverTrainer::SolverTrainer(const models::SolverNetConfig& net_config, const TrainerOptions& options, uint64_t seed)
    : options_(options), net_(net_config, store_), optimizer_(Initialized(store_, seed), options.rmsprop) {}

UpdateStats SolverTrainer::Update(const TrajectoryBatch& batch) {
  const BatchShape& s = batch.shape;
  const models::SolverNetConfig& c = net_.config();
  SSC_CHECK_EQ(s.height, c.height);
  SSC_CHECK_EQ(s.width, c.width);
  SSC_CHECK_EQ(s.channels, c.channels_in);
  SSC_CHECK_EQ(s.num_actions, c.num_actions);
  SSC_CHECK_EQ(s.goal_dim, c.goal_dim);
  SSC_CHECK_EQ(s.state_size, net_.state_size());
  graph_.Reset();
  const auto out = net_.Unroll(graph_, s.unroll_length + 1, s.batch_size, batch.observations, batch.goals,
                               batch.episode_start, batch.initial_state);
  UpdateStats st;
  st.loss = BuildImpalaLoss(out.logits, out.values, batch, options_.loss);
  st.total_loss = st.loss.total.item();
  store_.ZeroGrad();
  graph_.Backward(st.loss.total);
  st.grad_norm = nn::ClipGradNorm(store_.grads(), options_.grad_clip);
  optimizer_.SetLearningRate(learning_rate());
  optimizer_.Step(store_);
  ++updates_;
  frames_ += static_cast<int64_t>(s.unroll_length) * s.batch_size;
  return st;
}

float SolverTrainer::learning_rate() const {
  const float lr = options_.rmsprop.learning_rate;
  if (options_.lr_anneal_updates <= 0) return lr;
  const double left = 1.0 - static_cast<double>(updates_) / static_cast<double>(options_.lr_anneal_updates);
  return lr * static_cast<float>(std::max(0.0, left));
}

nn::Checkpoint SolverTrainer::MakeCheckpoint() const {
  nn::Checkpoint ckpt = nn::MakeCheckpoint(store_, &optimizer_);
  ckpt.counters["updates"] = updates_;
  ckpt.counters["frames"] = frames_;
  ckpt.metadata = "solver";
  return ckpt;
}

Status SolverTrainer::Restore(const nn::Checkpoint& ckpt) {
  const auto u = ckpt.counters.find("updates");
  const auto f = ckpt.counters.find("frames");
  if (u == ckpt.counters.end() || f == ckpt.counters.end()) {
    return DataLoss("checkpoint has no 'updates'/'frames' counters (not a solver checkpoint)");
  }
  SSC_RETURN_IF_ERROR(nn::RestoreCheckpoint(ckpt, store_, &optimizer_));
  updates_ = u->second;
  frames_ = f->second;
  return Status::Ok();
}

}  // namespace ssc::solver
