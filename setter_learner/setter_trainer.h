// The setter learner's training step without any transport (paper section 3.3 and the
// "Setter-Learner loop" of appendix A.2): setter (RealNVP), judge, optional desirability
// critic and optional conditioning ResNet, their Adam optimizers, and checkpoints of all of
// it. The setter_learner process feeds it from DDS through a SetterReplay; tests feed it
// directly.
//
// One Step(batch):
//   1. judge: sigmoid cross-entropy of J(g [, features]) against the solver's success;
//   2. desirability on: critic D on E_desired[D(g)] - E_setter[D(S(z,f))], then its
//      parameters are clipped to [-clip, clip] (before the setter step, appendix A);
//   3. setter: one step on the weighted sum of the enabled losses (z ~ N(0,I), f ~ U(0,1) per
//      batch row, conditioned on that row's episode):
//        validity     -log p(g_achieved + xi | f), xi ~ U(0, delta * range) per coordinate,
//                     over the rows with an achieved goal, each with its own f ~ U(0,1)
//        feasibility  (J(S(z,f)) - logit f)^2, gradient through the judge (not stepped by it);
//                     or its group or blend form (FeasibilityForm)
//        coverage     log p(S(z,f) | f)
//        desirability beta * D(S(z,f)): minimising moves the setter toward low D, which the
//                     critic assigns to desired goals
//      and, when switched on, the anti-collapse remedies (loss normalisation, entropy floor;
//      bounded judge logits and label smoothing act on the judge).
//
// Parameter groups and optimizers: the conditioning ResNet is shared by setter and judge
// (appendix A.1) and trained by both losses, each through its own Adam (as one optimizer per
// model, both covering the shared network, would). Stores: conditioning, setter flow, judge,
// critic, trainer state (running loss magnitudes, the blend form's weight); optimizers: judge,
// judge_conditioning, setter, setter_conditioning, critic (those that exist).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/setter_models.h"
#include "common/models/setter_net.h"
#include "common/nn/nn.h"
#include "setter_learner/setter_example.h"

namespace ssc::setter {

struct LossSwitch {
  bool on = true;
  float weight = 1.f;
};

enum class LossNormalization { kNone, kFeasibility, kAll };

// What the feasibility loss asks to have feasibility f (setter.feasibility_form).
//   kGoal  (paper, section 3.3): every goal, (J(S(z,f)) - logit f)^2.
//   kGroup: the average goal. The batch's rows form groups of `feasibility_group` that share
//          one f and one episode's conditioning; each group's loss is
//          (logit(mean_i sigmoid J_i) - logit f)^2. A setter can then meet f with a mixture
//          of goals the solver always solves and goals it never does, which is the only way
//          once it has mastered every valid goal; with coverage, that mixture spreads over the
//          whole valid region instead of folding onto its edge.
//   kBlend: (1 - a) kGoal + a kGroup, on the same grouped rows. a rises from 0 to 1 as the
//          judge's mean predicted success on the batch's achieved goals, m, goes from
//          `blend_from` to `blend_to`: m is the judge's estimate of how much of where the
//          solver goes it can reach on demand, so the setter proposes goals of intermediate
//          difficulty (the paper's curriculum) while the solver is learning, and meets f on
//          average once it has mastered the region it explores.
// `group_from_f` > 0 keeps the goal form for groups whose f is below it, whatever the form:
// the group form lets a low f be met with goals outside the valid region (on 2D location
// finding 40-79% of the setter's f = 0.25 mass before mastery, while the arm where the solver
// failed got 11-18%); the goal form asks each of them to be a goal the judge rates hard.
enum class FeasibilityForm { kGoal, kGroup, kBlend };

// What the validity loss fits.
//   kAchieved (paper): every episode's achieved goal, whatever goal the solver was given. When
//          the episodes' goals come from the setter itself, that is the setter's own law as far
//          as the solver follows it: any law on the region the solver reaches is a fixed point,
//          so validity keeps whatever share each part of that region had.
//   kInverseDensity: the achieved goals of the successful episodes only, each weighted by
//          1 / q(goal | f), q the current setter's density at the goal the episode was given
//          (with its f and conditioning) and the weights normalised to mean 1 over the batch,
//          clipped at `validity_weight_clip` and normalised again. An episode drawn from q with
//          success probability P(g) then weighs P(g) dg: validity fits the goals the solver
//          reaches on demand, each as often as under a uniform draw over the goal box, which
//          on a mastered region is its uniform law (the oracle's on 2D location finding).
//          The weights use the learner's newest setter, not the version the actor drew from,
//          and p itself where the actors cut its peaks (actor.setter_density_cap).
enum class ValidityWeighting { kAchieved, kInverseDensity };

struct SetterOptions {
  nn::AdamOptions adam{/*learning_rate=*/3e-4f};  // setter.learning_rate (every optimizer)
  int batch_size = 64;                             // setter.batch_size
  int replay_capacity = 10000;                     // setter.replay_capacity
  double replay_ratio = 1.0;                       // setter.replay_ratio (the learner loop's)
  float validity_noise = 0.02f;                    // setter.validity_noise (fraction of the range)
  ValidityWeighting validity_weighting = ValidityWeighting::kAchieved;  // setter.validity_weighting
  float validity_weight_clip = 10.f;                                    // setter.validity_weight_clip
  LossSwitch validity{true, 1.f}, feasibility{true, 1.f}, coverage{true, 1.f};
  LossSwitch desirability{false, 1.f};             // weight = beta_des
  FeasibilityForm feasibility_form = FeasibilityForm::kGoal;  // setter.feasibility_form
  int feasibility_group = 8;                                   // setter.feasibility_group
  float blend_from = 0.5f;                                     // setter.feasibility_blend_from
  float blend_to = 0.8f;                                       // setter.feasibility_blend_to
  float group_from_f = 0.f;                                    // setter.feasibility_group_from_f
  std::vector<int> critic_hidden = {64, 64, 64};   // setter.critic_hidden
  float critic_clip = 0.1f;                        // setter.critic_clip
  float label_smoothing = 0.f;                     // judge.label_smoothing
  LossNormalization loss_normalization = LossNormalization::kNone;
  float loss_normalization_decay = 0.99f;
  float entropy_floor_weight = 0.f;                // 0: off
  float entropy_floor_gap = 1.f;                   // nats below the uniform entropy of the box
  // A barrier on the region the solver has been (setter.support_*; weight 0: off). The paper's
  // validity, -log p(g_achieved | f), asks the setter to cover the achieved goals but costs
  // little for mass elsewhere, so feasibility is free to meet a low f with goals the solver
  // could never reach. The trainer keeps the last `support_memory` achieved goals of its
  // batches (successes and failures: the solver was there either way); each setter sample g
  // pays relu(d(g)^2 / r^2 - 1), d its distance to the nearest remembered goal with every
  // coordinate in units of its range and r = `support_radius`. Inside that region the term is
  // 0, so where feasibility can be met inside (a frontier the solver has not mastered) the
  // setter meets it there; where it cannot (a mastered region), feasibility still wins at a
  // weight well below its own. One region for every episode: unconditioned setters only.
  // support_outer_radius R > r makes the barrier a band: in q = d^2 it is the tent
  // relu(min(q, r^2 + R^2 - q) / r^2 - 1), rising from r, falling from sqrt((r^2 + R^2) / 2)
  // and 0 again from R on, so a sample in the band's outer half is pushed outward and goals
  // far past the region are free (0: the barrier grows without bound).
  float support_weight = 0.f;
  float support_radius = 0.05f;
  float support_outer_radius = 0.f;
  int support_memory = 4096;

  // The setter.* training keys and judge.label_smoothing.
  static Result<SetterOptions> FromConfig(const Config& config);
  Status Validate() const;
};

struct JudgeStepStats {
  float loss = 0.f;          // mean sigmoid cross-entropy (against the smoothed targets)
  float accuracy = 0.f;      // fraction with (J > 0) == success
  std::optional<float> auc;  // nullopt when the batch has one class only
  float mean_logit = 0.f;
  float success_rate = 0.f;  // of the batch
};

struct SetterLossStats {
  // Values of the enabled losses before their weights (nullopt: off, or no validity sample);
  // validity under kInverseDensity is its mean with the inverse-density weights.
  std::optional<float> validity, feasibility, coverage, desirability, entropy_floor;
  // support_weight > 0: the barrier's mean, and the fraction of this step's setter samples
  // outside the remembered region (beyond the radius, whether or not a band charges them);
  // nullopt before any achieved goal.
  std::optional<float> support, support_outside;
  int validity_samples = 0;
  // kInverseDensity: the effective sample size of the validity weights over validity_samples,
  // (sum w)^2 / (m sum w^2), in (0, 1] (nullopt otherwise or without a sample).
  std::optional<float> validity_ess;
  float total = 0.f;    // the optimised sum (weights and normalisation applied)
  float entropy = 0.f;  // -mean log p(S(z,f) | f) of this step's samples (nats)
  // Blend form only: the judge's mean sigmoid J on the batch's achieved goals (nullopt without
  // an achieved goal) and the weight a of the group form this step.
  std::optional<float> achieved_feasibility, blend;
};

struct SetterStepStats {
  int64_t step = 0;  // steps() after this one
  JudgeStepStats judge;
  std::optional<float> wasserstein;  // desirability on: E_setter[D] - E_desired[D] before the critic step
  SetterLossStats setter;
};

// The validity weights of kInverseDensity for log-densities log q [m]: w_i proportional to
// 1 / q_i, normalised to mean 1, clipped at `clip` (>= 1) and normalised to mean 1 again.
std::vector<float> InverseDensityWeights(std::span<const float> log_q, float clip);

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

  // The three updates of one setter-learner step, in this order (one batch for all three).
  SetterStepStats Step(std::span<const SetterExample> batch);
  // Its parts, also usable alone (tests train a judge or a setter in isolation).
  JudgeStepStats TrainJudge(std::span<const SetterExample> batch);
  // Requires desirability on. Returns the Wasserstein estimate before the update.
  float TrainCritic(std::span<const SetterExample> batch);
  SetterLossStats TrainSetter(std::span<const SetterExample> batch);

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
  // Unchanged on error (layout, optimizer sizes, missing counters or RNG, or a checkpoint
  // written under other fixed constants).
  Status Restore(const nn::Checkpoint& ckpt);

  int64_t steps() const { return steps_; }
  const SetterOptions& options() const { return options_; }
  // "setter" and the config keys that scale the nets' inputs and outputs without being
  // parameters: the layout hash does not see them, yet the same parameters under another value
  // are another density (setter.squash_scale, setter.edge_margin) or another net (the feature
  // scales). E.g. "setter setter.squash_scale=1 setter.edge_margin=0.01 ...".
  std::string ConstantsMetadata() const;
  const models::SetterNetConfig& net_config() const { return net_config_; }
  const models::JudgeConfig& judge_config() const { return judge_.config(); }
  // Entropy of the uniform distribution on the goal box: sum log(high - low) (nats).
  double uniform_entropy() const { return uniform_entropy_; }
  // The running loss magnitudes of setter.loss_normalization: validity, feasibility,
  // coverage, desirability (0 until a loss has been seen).
  std::span<const float> loss_magnitudes() const;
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
  // One batch as graph inputs.
  struct Columns {
    int64_t n = 0;
    std::vector<float> goals, labels, feasibility, floats, desired, achieved;
    std::vector<uint8_t> obs;
    std::vector<int> achieved_rows;
  };
  void Gather(std::span<const SetterExample> batch);
  // Adds the batch's achieved goals to the support memory, then returns the barrier over the
  // generated goals [n, d] (an invalid Tensor while the memory is empty) and its stats.
  nn::Tensor SupportBarrier(nn::Tensor goals, SetterLossStats& st);
  void GatherConditioning(std::span<const SetterExample> rows, int64_t n);
  nn::Tensor Features(int64_t n);  // from columns_.floats / obs
  std::vector<nn::ParamEntry> CombinedLayout(bool publish_only) const;
  std::vector<nn::ParamStore*> Stores();
  std::vector<const nn::ParamStore*> Stores() const;

  models::SetterNetConfig net_config_;
  SetterOptions options_;
  nn::ParamStore cond_store_, flow_store_, judge_store_, critic_store_, state_store_;
  models::SetterFeatures features_;
  models::RealNvp flow_;
  models::Judge judge_;
  std::unique_ptr<models::WassersteinCritic> critic_;
  int loss_magnitude_ = -1;  // index in state_store_
  int blend_ = -1;           // index in state_store_: the blend form's last weight (for a batch
                             // without achieved goals)
  int support_memory_ = -1;  // index in state_store_ (support_weight > 0): [support_memory, d]
                             // achieved goals in units of the range, a ring
  int support_fill_ = -1;    // index in state_store_: {goals held, next slot}
  std::unique_ptr<nn::Adam> judge_opt_, judge_cond_opt_, setter_opt_, setter_cond_opt_, critic_opt_;
  std::vector<Group> groups_;
  uint64_t publish_hash_ = 0;
  double uniform_entropy_ = 0;
  Rng rng_;
  nn::Graph graph_;
  Columns columns_;
  int64_t steps_ = 0;
};

}  // namespace ssc::setter
