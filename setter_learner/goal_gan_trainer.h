// The Goal GAN's training step without any transport (paper appendix D; Florensa et al. 2017,
// section 4): labels goals from their attempts, and trains an LSGAN generator and discriminator
// on the labelled goals. setter_learner (setter.algorithm goal_gan, goal_gan_learner.cc) feeds it
// from DDS; tests feed it directly.
//
// The LSGAN objective with goal labels y (1: intermediate), Florensa et al. eq. (5)-(6):
//   D: min E_labelled[ y (D(g) - b)^2 + (1 - y) (D(g) - a)^2 ] + E_z[ (D(G(z)) - a)^2 ]
//   G: min E_z[ (D(G(z)) - c)^2 ]
// with a = -1, b = 1, c = 0 as their paper states (goal_gan.lsgan_a/b/c; their code trains the
// generator towards c = 1). One step = one discriminator update on a batch of labelled goals and
// as many generated ones, then one generator update on fresh noise: their FCGAN.train with its
// default 1 + 1 iterations per outer iteration, batch 64. Adam at 5e-4 for both (appendix D,
// "determined by a sweep"; their code: RMSProp 1e-3).
//
// Asynchronous as in appendix D: instead of rounds of (label ~300 goals, 300 GAN iterations on
// them, Florensa et al.'s maze defaults), the learner keeps the newest goal_gan.label_capacity
// (300) labelled goals and takes goal_gan.replay_ratio (1) steps per newly labelled goal, so the
// GAN trains at their rate while the solver keeps acting. Before the first labels the generator
// is pretrained towards the uniform law on the goal box (Florensa et al.'s pretrain_uniform: all
// of 10,000 uniform goals labelled 1, goal_gan.pretrain_steps = 500 iterations).
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/base/meters.h"
#include "common/base/rng.h"
#include "common/base/status.h"
#include "common/models/setter_models.h"
#include "common/nn/nn.h"

namespace ssc::setter {

// The goal_gan.* keys of the learner's side (goal_gan_keys.cc); the member initializers are the
// defaults.
struct GoalGanOptions {
  nn::AdamOptions adam{/*learning_rate=*/5e-4f};  // goal_gan.learning_rate (paper appendix D)
  int batch_size = 64;                             // goal_gan.batch_size (Florensa et al.'s code)
  float lsgan_a = -1.f, lsgan_b = 1.f, lsgan_c = 0.f;  // goal_gan.lsgan_a/b/c (Florensa et al. section 4.2)
  int label_capacity = 300;                        // goal_gan.label_capacity
  double replay_ratio = 1.0;                       // goal_gan.replay_ratio
  int pretrain_steps = 500;                        // goal_gan.pretrain_steps
  int64_t max_pending = 100000;                    // goal_gan.max_pending
  static Result<GoalGanOptions> FromConfig(const Config& config);
};
const ConfigTable<GoalGanOptions>& GoalGanKeys();

struct LabelledGoal {
  std::vector<float> goal;
  bool intermediate = false;
};

// Collects the attempts of each goal by (actor id, actor run, goal id) and labels a goal once all
// its attempts have arrived (GoalGanLabelOptions). At most max_pending goals wait; beyond that
// the oldest is dropped (an actor that stopped, or an episode result lost on the way).
class GoalLabeler {
 public:
  GoalLabeler(const models::GoalGanLabelOptions& options, int64_t max_pending);
  // One attempt of a goal; its label when it was the last one.
  std::optional<LabelledGoal> Add(uint32_t actor_id, uint64_t run_id, uint64_t goal_id, std::span<const float> goal,
                                  bool success);
  int64_t labelled() const { return labelled_; }
  int64_t intermediate() const { return intermediate_; }
  int64_t dropped() const { return dropped_; }  // goals dropped before all their attempts arrived
  int64_t pending() const { return static_cast<int64_t>(pending_.size()); }

 private:
  using Key = std::tuple<uint32_t, uint64_t, uint64_t>;
  struct Pending {
    std::vector<float> goal;
    int attempts = 0, successes = 0;
    uint64_t order = 0;
  };
  models::GoalGanLabelOptions options_;
  int64_t max_pending_;
  std::map<Key, Pending> pending_;
  std::map<uint64_t, Key> by_order_;  // arrival order of the pending goals, oldest first
  uint64_t next_order_ = 0;
  int64_t labelled_ = 0, intermediate_ = 0, dropped_ = 0;
};

class GoalGanTrainer {
 public:
  GoalGanTrainer(const models::GoalGanConfig& config, const GoalGanOptions& options, uint64_t seed);
  GoalGanTrainer(const GoalGanTrainer&) = delete;
  GoalGanTrainer& operator=(const GoalGanTrainer&) = delete;

  // One discriminator and one generator update (the top of this file). Stats: gan.d_loss,
  // gan.g_loss, gan.d_labelled (D's mean score on the labelled goals), gan.d_generated,
  // gan.intermediate_fraction (of the batch's labels). Counts as a step.
  NamedScalars Step(std::span<const LabelledGoal> batch);
  // `steps` updates on goals uniform over the box, all labelled 1 (not counted as steps).
  void PretrainUniform(int steps);

  // Goals G(z) [n * goal_dim] for noise z [n * goal_dim]; n goals from the trainer's RNG.
  std::vector<float> Generate(std::span<const float> noise);
  std::vector<float> Sample(int n);
  // D(g) [n] for goals [n * goal_dim].
  std::vector<float> Scores(std::span<const float> goals);

  // The published generator: load into a GoalGanGenerator's store (the actor's).
  std::span<const float> PublishBlob() const { return gen_store_.values(); }
  uint64_t publish_layout_hash() const { return gen_store_.layout_hash(); }

  // Both nets, both optimizers, the step counter and the RNG.
  nn::Checkpoint MakeCheckpoint() const;
  // Unchanged on error.
  Status Restore(const nn::Checkpoint& ckpt);

  int64_t steps() const { return steps_; }
  const models::GoalGanConfig& config() const { return config_; }
  const GoalGanOptions& options() const { return options_; }

 private:
  NamedScalars Update(std::span<const float> goals, std::span<const float> labels, int64_t n);
  std::vector<nn::ParamEntry> CombinedLayout() const;
  std::string Metadata() const;

  models::GoalGanConfig config_;
  GoalGanOptions options_;
  nn::ParamStore gen_store_, disc_store_;
  models::GoalGanGenerator generator_;
  models::GoalGanDiscriminator discriminator_;
  std::unique_ptr<nn::Adam> gen_opt_, disc_opt_;
  Rng rng_;
  nn::Graph graph_;
  std::vector<float> goals_, labels_, noise_;  // Step's packed batch
  int64_t steps_ = 0;
};

}  // namespace ssc::setter
