#include "solver_learner/trainer.h"

#include <algorithm>

#include "common/base/check.h"

namespace ssc::solver {

Result<TrainerOptions> TrainerOptions::FromConfig(const Config& cfg) { return TrainerKeys().Read(cfg); }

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
  st.learning_rate = learning_rate();
  optimizer_.SetLearningRate(st.learning_rate);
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
