// The setter side's other networks (paper section 3.3, appendices A and D): the judge, the
// Wasserstein desirability critic, the Goal GAN generator/discriminator, and the
// observation-conditioning ResNet shared by setter and judge.
#pragma once

#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/models/layers.h"
#include "common/nn/nn.h"

namespace ssc::models {

// Judge J(g [, features]): MLP (3 x 64, leaky ReLU) -> one feasibility logit. With a logit
// bound b > 0 the logit is b tanh(raw / b): |J| < b, so a judge that has seen only successes
// cannot drive (J - logit f)^2 of the feasibility loss arbitrarily high.
struct JudgeConfig {
  int goal_dim = 1;
  int feature_dim = 0;           // conditioning features concatenated to the goal (0: none)
  float feature_scale = 1e-6f;   // judge.feature_scale (paper: 1e-7 alchemy / 1e-6 recoloured colour finding)
  int hidden = 64;               // judge.hidden
  int layers = 3;                // judge.layers
  float logit_bound = 0.f;       // judge.logit_bound (0: unbounded, the paper)
  // The keys above (JudgeKeys); the dimensions as given.
  static Result<JudgeConfig> FromConfig(const Config& config, int goal_dim, int feature_dim);
};
// The judge.* keys (setter_models_keys.cc).
const ConfigTable<JudgeConfig>& JudgeKeys();
class Judge {
 public:
  Judge(const JudgeConfig& config, nn::ParamStore& store, const std::string& prefix = "judge");
  // goal [N, G], features [N, F] (omit when F = 0) -> logits [N, 1].
  nn::Tensor Logit(nn::Graph& g, nn::Tensor goal, nn::Tensor features = {}) const;
  const JudgeConfig& config() const { return config_; }
  std::vector<int> ParamIndices() const { return mlp_.ParamIndices(); }

 private:
  JudgeConfig config_;
  Mlp mlp_;
};

// Desirability critic D(g) (Wasserstein, Arjovsky et al. 2017): MLP -> one score. Lipschitz
// through parameter clipping: call ClipParameters() before each setter step (paper: c = 0.1).
struct CriticConfig {
  int goal_dim = 1;
  std::vector<int> hidden = {64, 64, 64};
  float clip = 0.1f;
};
class WassersteinCritic {
 public:
  WassersteinCritic(const CriticConfig& config, nn::ParamStore& store, const std::string& prefix = "critic");
  nn::Tensor Score(nn::Graph& g, nn::Tensor goal) const;  // [N, G] -> [N, 1]
  // Clamps every critic parameter in the store to [-clip, clip].
  void ClipParameters() const;
  std::vector<int> ParamIndices() const { return mlp_.ParamIndices(); }
  const CriticConfig& config() const { return config_; }

 private:
  CriticConfig config_;
  nn::ParamStore* store_;
  Mlp mlp_;
};

// Goal GAN (Florensa et al. 2017; paper appendix D). The generator maps noise z ~ N(0, I) of
// the goal's dimension (appendix D: "a latent noise vector ... of the same dimensionality as
// the goal outputs") to goals inside the bounds through the same (2/pi) atan squashing as the
// setter; the discriminator (LSGAN) maps a goal to one score. MLPs with leaky ReLUs: appendix D
// found the RealNVP collapse to modes here.
struct GoalGanConfig {
  int goal_dim = 1;                                  // also the noise's dimension
  std::vector<float> low, high;
  std::vector<int> generator_hidden = {64, 64, 64};  // goal_gan.generator_hidden (paper: 3 x 64 location, 3 x 128 colour)
  std::vector<int> discriminator_hidden = {128, 128, 128};  // goal_gan.discriminator_hidden (paper: 3 x 128)
  // The goal_gan.* sizes (GoalGanKeys) over the goal box [low, high].
  static Result<GoalGanConfig> FromConfig(const Config& config, std::vector<float> low, std::vector<float> high);
  // The published generator's model name (process::ParamPublisher): "goal_gan_generator" and the
  // goal box the layout hash does not see, e.g. "goal_gan_generator goal_box=0:16,0:16".
  std::string ParamsModel() const;
};
// The goal_gan.* network sizes (setter_models_keys.cc).
const ConfigTable<GoalGanConfig>& GoalGanKeys();

// How a Goal GAN goal is labelled, what actors (who repeat it) and the learner (who labels it)
// agree on (paper appendix D; Florensa et al. 2017, section 4.1): each goal is attempted
// `attempts` times and is of intermediate difficulty (label 1, "GOID") iff its success rate
// over them lies strictly between r_min and r_max.
struct GoalGanLabelOptions {
  // goal_gan.attempts. Appendix D does not say how often; Florensa's code labels each goal from
  // n_traj = 3 rollouts in most of its experiments (curriculum/experiments/goals/*).
  int attempts = 3;
  double r_min = 0.1;  // goal_gan.r_min (Florensa et al.: R_min = 0.1)
  double r_max = 0.9;  // goal_gan.r_max (R_max = 0.9)
  static Result<GoalGanLabelOptions> FromConfig(const Config& config);
  // r_min < successes / attempts < r_max.
  bool Intermediate(int successes) const;
};
const ConfigTable<GoalGanLabelOptions>& GoalGanLabelKeys();
class GoalGanGenerator {
 public:
  GoalGanGenerator(const GoalGanConfig& config, nn::ParamStore& store, const std::string& prefix = "gan_generator");
  nn::Tensor Generate(nn::Graph& g, nn::Tensor noise) const;  // [N, goal_dim] -> [N, goal_dim]
  const GoalGanConfig& config() const { return config_; }

 private:
  GoalGanConfig config_;
  Mlp mlp_;
  std::vector<float> half_range_, mid_;
};
class GoalGanDiscriminator {
 public:
  GoalGanDiscriminator(const GoalGanConfig& config, nn::ParamStore& store,
                       const std::string& prefix = "gan_discriminator");
  // [N, G] -> [N, 1]. The goal enters the MLP rescaled from the box to [-1, 1] (Florensa et
  // al.'s code normalises goals by the box the same way), so its first layer's scale does not
  // depend on the goal's units.
  nn::Tensor Score(nn::Graph& g, nn::Tensor goal) const;

 private:
  int goal_dim_;
  Mlp mlp_;
  std::vector<float> inv_half_range_, neg_mid_;
};

// Conditioning network shared by setter and judge (not the solver's weights): the solver's
// ResNet shape over the first observation, uint8 -> [N, torso] features. Scaling by the
// fixed constants happens in the setter/judge (their feature_scale).
class ConditioningNet {
 public:
  ConditioningNet(const ResNetConfig& config, nn::ParamStore& store, const std::string& prefix = "conditioning");
  // obs uint8 [N, H, W, C] -> [N, torso].
  nn::Tensor Features(nn::Graph& g, int64_t n, std::span<const uint8_t> obs) const;
  nn::Tensor Features(nn::Graph& g, nn::Tensor image) const { return torso_.Forward(g, image); }
  int feature_dim() const { return torso_.config().torso; }

 private:
  ResNetTorso torso_;
};

}  // namespace ssc::models
