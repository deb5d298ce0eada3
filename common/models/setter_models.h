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

// Goal GAN (Florensa et al. 2017; paper appendix D). The generator maps noise [N, noise_dim]
// to goals inside the bounds through the same (2/pi) atan squashing as the setter; the
// discriminator (LSGAN) maps a goal to one score.
struct GoalGanConfig {
  int goal_dim = 1;
  std::vector<float> low, high;
  int noise_dim = 4;
  std::vector<int> generator_hidden = {64, 64, 64};  // paper: 3 x 64 or 3 x 128
  std::vector<int> discriminator_hidden = {128, 128, 128};
};
class GoalGanGenerator {
 public:
  GoalGanGenerator(const GoalGanConfig& config, nn::ParamStore& store, const std::string& prefix = "gan_generator");
  nn::Tensor Generate(nn::Graph& g, nn::Tensor noise) const;  // [N, noise_dim] -> [N, G]

 private:
  GoalGanConfig config_;
  Mlp mlp_;
  std::vector<float> half_range_, mid_;
};
class GoalGanDiscriminator {
 public:
  GoalGanDiscriminator(const GoalGanConfig& config, nn::ParamStore& store,
                       const std::string& prefix = "gan_discriminator");
  nn::Tensor Score(nn::Graph& g, nn::Tensor goal) const;  // [N, G] -> [N, 1]

 private:
  Mlp mlp_;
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
