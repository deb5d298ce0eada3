#include "common/models/setter_models.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace ssc::models {

using nn::Graph;
using nn::Tensor;

Result<JudgeConfig> JudgeConfig::FromConfig(const Config& config, int goal_dim, int feature_dim) {
  SSC_ASSIGN_OR_RETURN(JudgeConfig c, JudgeKeys().Read(config));
  c.goal_dim = goal_dim;
  c.feature_dim = feature_dim;
  if (goal_dim < 1) return InvalidArgument("judge goal dimension must be >= 1");
  if (feature_dim < 0) return InvalidArgument("judge feature dimension must be >= 0");
  return c;
}

Judge::Judge(const JudgeConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(config),
      mlp_(store, prefix,
           {config.goal_dim + config.feature_dim, std::vector<int>(static_cast<size_t>(config.layers), config.hidden),
            1, Activation::kLeakyRelu}) {}

Tensor Judge::Logit(Graph& g, Tensor goal, Tensor features) const {
  SSC_CHECK_MSG(goal.valid() && goal.shape().rank() == 2 && goal.dim(1) == config_.goal_dim,
                "judge goal must be [N," + std::to_string(config_.goal_dim) + "]");
  Tensor raw;
  if (config_.feature_dim == 0) {
    SSC_CHECK_MSG(!features.valid(), "judge configured without features was given features");
    raw = mlp_.Forward(g, goal);
  } else {
    SSC_CHECK_MSG(features.valid() && features.shape() == (nn::Shape{goal.dim(0), config_.feature_dim}),
                  "judge features must be [N," + std::to_string(config_.feature_dim) + "]");
    raw = mlp_.Forward(g, nn::Concat({goal, features * config_.feature_scale}, -1));
  }
  if (config_.logit_bound <= 0.f) return raw;
  return nn::Tanh(raw * (1.f / config_.logit_bound)) * config_.logit_bound;
}

WassersteinCritic::WassersteinCritic(const CriticConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(config), store_(&store), mlp_(store, prefix, {config.goal_dim, config.hidden, 1, Activation::kLeakyRelu}) {
  SSC_CHECK_GT(config.clip, 0.f);
}

Tensor WassersteinCritic::Score(Graph& g, Tensor goal) const { return mlp_.Forward(g, goal); }

void WassersteinCritic::ClipParameters() const {
  for (int i : mlp_.ParamIndices()) {
    float* v = store_->value(i);
    const int64_t n = store_->entry(i).shape.size();
    for (int64_t k = 0; k < n; ++k) v[k] = std::clamp(v[k], -config_.clip, config_.clip);
  }
}

namespace {
const GoalGanConfig& CheckedGan(const GoalGanConfig& c) {
  SSC_CHECK_GE(c.goal_dim, 1);
  SSC_CHECK_GE(c.noise_dim, 1);
  SSC_CHECK_EQ(static_cast<int>(c.low.size()), c.goal_dim);
  SSC_CHECK_EQ(static_cast<int>(c.high.size()), c.goal_dim);
  return c;
}
}  // namespace

GoalGanGenerator::GoalGanGenerator(const GoalGanConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(CheckedGan(config)),
      mlp_(store, prefix, {config.noise_dim, config.generator_hidden, config.goal_dim, Activation::kLeakyRelu}) {
  for (int i = 0; i < config.goal_dim; ++i) {
    const float lo = config.low[static_cast<size_t>(i)], hi = config.high[static_cast<size_t>(i)];
    SSC_CHECK_LT(lo, hi);
    half_range_.push_back(0.5f * (hi - lo));
    mid_.push_back(0.5f * (hi + lo));
  }
}

Tensor GoalGanGenerator::Generate(Graph& g, Tensor noise) const {
  const Tensor y = nn::Atan(mlp_.Forward(g, noise)) * static_cast<float>(2.0 / std::numbers::pi);
  return y * g.Constant({config_.goal_dim}, half_range_) + g.Constant({config_.goal_dim}, mid_);
}

GoalGanDiscriminator::GoalGanDiscriminator(const GoalGanConfig& config, nn::ParamStore& store,
                                           const std::string& prefix)
    : mlp_(store, prefix, {CheckedGan(config).goal_dim, config.discriminator_hidden, 1, Activation::kLeakyRelu}) {}

Tensor GoalGanDiscriminator::Score(Graph& g, Tensor goal) const { return mlp_.Forward(g, goal); }

ConditioningNet::ConditioningNet(const ResNetConfig& config, nn::ParamStore& store, const std::string& prefix)
    : torso_(store, prefix, config) {}

Tensor ConditioningNet::Features(Graph& g, int64_t n, std::span<const uint8_t> obs) const {
  const ResNetConfig& c = torso_.config();
  return torso_.Forward(g, ImageInput(g, obs, n, c.height, c.width, c.in_channels));
}

}  // namespace ssc::models
