// The setter learner's training step without any transport (paper section 3.3 and the
// "Setter-Learner loop" of appendix A.2): setter (RealNVP), judge, optional desirability
// critic and optional conditioning ResNet, their Adam optimizers, and checkpoints of all of
// it. The setter_learner process feeds it from DDS through a SetterReplay; tests feed it
// directly.
//
// One Step(batch), on one batch of columns shared by all three updates:
//   1. judge: sigmoid cross-entropy of J(g [, features]) against the solver's success;
//   2. desirability on: critic D on E_desired[D(g)] - E_setter[D(S(z,f))], then its
//      parameters are clipped to [-clip, clip] (before the setter step, appendix A);
//   3. setter: one step on sum_k weight_k * loss_k over the enabled loss terms
//      (setter_learner/terms/: validity, feasibility, coverage, desirability, entropy_floor,
//      support), z ~ N(0,I), f ~ U(0,1) per batch row, conditioned on that row's episode.
//
// Parameter groups and optimizers: the conditioning ResNet is shared by setter and judge
// (appendix A.1), whose fixed feature scales (setter.feature_scale 0.1, judge.feature_scale
// 1e-6..1e-7) set how hard each pulls on it. One Adam steps it once per Step on the sum of
// both losses' gradients: two optimizers would each renormalise their own gradient and undo
// that down-weighting. Stores: conditioning, setter flow, judge, critic, trainer state (what
// the terms carry across steps); optimizers: judge, setter, conditioning, critic (those that
// exist).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/setter_models.h"
#include "common/models/setter_net.h"
#include "common/nn/nn.h"
#include "common/base/meters.h"
#include "setter_learner/setter_example.h"
#include "setter_learner/terms/term.h"

namespace ssc::setter {

struct SetterOptions {
  nn::AdamOptions adam{/*learning_rate=*/3e-4f};  // setter.learning_rate (every optimizer)
  int batch_size = 64;                             // setter.batch_size
  int replay_capacity = 10000;                     // setter.replay_capacity
  double replay_ratio = 1.0;                       // setter.replay_ratio (the learner loop's)
  TermOptionsSet terms;                            // every registered loss term's options

  template <class T>
  T& term() {
    return terms.Get<T>();
  }
  template <class T>
  const T& term() const {
    return terms.Get<T>();
  }

  // The keys above (SetterKeys) and every registered term's (its file's table).
  static Result<SetterOptions> FromConfig(const Config& config);
  // The keys' ranges (a struct built in code is checked against the same tables as a config),
  // then every term's own checks.
  Status Validate() const;
};

// The setter learner's training keys above (setter_trainer_keys.cc).
const ConfigTable<SetterOptions>& SetterKeys();

// Step's stats: the step counter after it and the named scalars of its parts:
//   judge.loss, judge.accuracy, judge.auc (both classes in the batch), judge.mean_logit,
//   judge.success_rate; wasserstein (desirability on: E_setter[D] - E_desired[D] before the
//   critic step); setter_loss.<term> for every enabled term with a loss this step (before its
//   weight), setter_loss.total (the optimised sum; absent when no term had a loss),
//   setter_entropy (-mean log p(S(z,f) | f), nats) and the terms' own stats
//   (achieved_feasibility, feasibility_blend, support_outside, validity_samples).
struct StepStats {
  int64_t step = 0;
  NamedScalars scalars;
};

class SetterTrainer {
 public:
  // `judge.goal_dim` / `feature_dim` must match `net` (SSC_CHECK); use Create from a config.
  SetterTrainer(const models::SetterNetConfig& net, const models::JudgeConfig& judge, const SetterOptions& options,
                uint64_t seed);
  SetterTrainer(const SetterTrainer&) = delete;
  SetterTrainer& operator=(const SetterTrainer&) = delete;
  static Result<std::unique_ptr<SetterTrainer>> Create(const Config& config, const models::SetterEnvSpec& spec,
                                                       uint64_t seed);

  // Whether `e` fits this trainer (sizes, finiteness, the desired goal when desirability is
  // on); InvalidArgument with a one-line reason otherwise. Step requires valid examples.
  Status Validate(const SetterExample& e) const;
  // The columns this trainer reads (for SetterReplay and PackBatch).
  const BatchShape& batch_shape() const { return shape_; }

  // The three updates of one setter-learner step, in this order, on one batch; the shared
  // ResNet takes one optimizer step on the judge's and the setter's gradients together.
  StepStats Step(const SetterBatch& batch);
  StepStats Step(std::span<const SetterExample> batch);  // packs, then Step
  // Its parts, also usable alone (tests train a judge or a setter in isolation); alone, each
  // steps the shared ResNet on its own loss's gradient.
  NamedScalars TrainJudge(const SetterBatch& batch);
  NamedScalars TrainJudge(std::span<const SetterExample> batch);
  // Requires desirability on. Returns the Wasserstein estimate before the update.
  float TrainCritic(const SetterBatch& batch);
  float TrainCritic(std::span<const SetterExample> batch);
  NamedScalars TrainSetter(const SetterBatch& batch);
  NamedScalars TrainSetter(std::span<const SetterExample> batch);

  // Evaluation, no training. `conditioning`: one example per row for conditioned setters (its
  // conditioning / first_observation), empty for "none".
  // Goals S(z, f) [n * goal_dim] for latents z [n * goal_dim] and f [n]; log p in log_prob if given.
  std::vector<float> Generate(std::span<const float> z, std::span<const float> f,
                              std::span<const SetterExample> conditioning, std::vector<float>* log_prob = nullptr);
  // log p(goal | f) [n] for goals [n * goal_dim] (through the clamped inverse).
  std::vector<float> LogProb(std::span<const float> goals, std::span<const float> f,
                             std::span<const SetterExample> conditioning);
  // Judge logits [n] for goals [n * goal_dim].
  std::vector<float> JudgeLogits(std::span<const float> goals, std::span<const SetterExample> conditioning);
  // Critic scores [n] (desirability on).
  std::vector<float> CriticScores(std::span<const float> goals);
  // goal dim 2 only (else FailedPrecondition): p(g | f) at the centres of an n x n grid over
  // the goal box, for each f in fs: out[k * n * n + iy * n + ix] with
  // g = (low0 + (ix + 0.5) range0 / n, low1 + (iy + 0.5) range1 / n). `conditioning`: the
  // episode to condition on (required when conditioned, else ignored; nullptr allowed).
  Result<std::vector<float>> DensityGrid(int n, std::span<const float> fs, const SetterExample* conditioning);

  // Published setter parameters (setter_net.h "Published blob"): load into SetterNet.
  std::vector<float> PublishBlob() const;
  uint64_t publish_layout_hash() const { return publish_hash_; }

  // Everything: parameters of every store, every optimizer's state, the step counter and the
  // trainer's RNG, so that a restored trainer's next Step equals the original's. The metadata
  // records the nets' fixed constants (ConstantsMetadata).
  nn::Checkpoint MakeCheckpoint() const;
  // Unchanged on error (layout, optimizer groups and sizes, missing counters or RNG, or a
  // checkpoint written under other fixed constants).
  Status Restore(const nn::Checkpoint& ckpt);

  int64_t steps() const { return steps_; }
  const SetterOptions& options() const { return options_; }
  // "setter" and the config keys that scale the nets' inputs and outputs without being
  // parameters: the layout hash does not see them, yet the same parameters under another value
  // are another density (setter.edge_margin) or another net (the feature scales). E.g.
  // "setter setter.edge_margin=0.01 setter.feature_scale=0.1 judge.feature_scale=1e-06".
  std::string ConstantsMetadata() const;
  const models::SetterNetConfig& net_config() const { return net_config_; }
  const models::JudgeConfig& judge_config() const { return judge_.config(); }
  // Entropy of the uniform distribution on the goal box: sum log(high - low) (nats).
  double uniform_entropy() const { return uniform_entropy_; }
  // The enabled terms, in the order they are summed.
  std::vector<std::string> term_names() const;
  nn::ParamStore& judge_store() { return judge_store_; }
  nn::ParamStore& setter_store() { return flow_store_; }
  nn::ParamStore& conditioning_store() { return cond_store_; }
  nn::ParamStore& critic_store() { return critic_store_; }

 private:
  struct Group {
    std::string name;
    nn::ParamStore* store;
    nn::Adam* adam;
  };
  struct EnabledTerm {
    std::string name;
    float weight;
    std::unique_ptr<SetterTerm> term;
  };
  // The updates without touching the shared ResNet's gradient or taking its step.
  NamedScalars JudgeUpdate(const SetterBatch& batch);
  NamedScalars SetterUpdate(const SetterBatch& batch);
  void BeginConditioning();  // zeroes the ResNet's gradient
  void StepConditioning();   // one Adam step of the ResNet on what has accumulated
  void GatherConditioning(std::span<const SetterExample> rows, int64_t n);
  nn::Tensor Features(int64_t n, std::span<const float> floats, std::span<const uint8_t> obs);
  nn::Tensor Features(const SetterBatch& b) { return Features(b.n, b.conditioning, b.observations); }
  std::vector<nn::ParamEntry> CombinedLayout(bool publish_only) const;
  std::vector<nn::ParamStore*> Stores();
  std::vector<const nn::ParamStore*> Stores() const;

  models::SetterNetConfig net_config_;
  SetterOptions options_;
  BatchShape shape_;
  nn::ParamStore cond_store_, flow_store_, judge_store_, critic_store_, state_store_;
  models::SetterFeatures features_;
  models::RealNvp flow_;
  models::Judge judge_;
  std::unique_ptr<models::WassersteinCritic> critic_;
  std::vector<EnabledTerm> terms_;
  std::unique_ptr<nn::Adam> judge_opt_, setter_opt_, cond_opt_, critic_opt_;
  std::vector<Group> groups_;
  uint64_t publish_hash_ = 0;
  double uniform_entropy_ = 0;
  Rng rng_;
  nn::Graph graph_;
  SetterBatch packed_;                  // the span overloads' batch
  std::vector<float> cond_floats_;      // Generate & co: the rows' conditioning
  std::vector<uint8_t> cond_obs_;
  int64_t steps_ = 0;
};

}  // namespace ssc::setter
