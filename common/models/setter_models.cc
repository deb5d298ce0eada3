#include "common/models/setter_models.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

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

Result<GoalGanConfig> GoalGanConfig::FromConfig(const Config& config, std::vector<float> low, std::vector<float> high) {
  SSC_ASSIGN_OR_RETURN(GoalGanConfig c, GoalGanKeys().Read(config));
  if (low.empty() || low.size() != high.size()) return InvalidArgument("Goal GAN goal box: low and high differ in size");
  for (size_t i = 0; i < low.size(); ++i)
    if (!(low[i] < high[i])) return InvalidArgument(fmt::format("Goal GAN goal box: dimension {} has low >= high", i));
  c.goal_dim = static_cast<int>(low.size());
  c.low = std::move(low);
  c.high = std::move(high);
  return c;
}

std::string GoalGanConfig::ParamsModel() const {
  std::string box;
  for (size_t i = 0; i < low.size(); ++i)
    box += fmt::format("{}{:.9g}:{:.9g}", i == 0 ? "" : ",", static_cast<double>(low[i]), static_cast<double>(high[i]));
  return "goal_gan_generator goal_box=" + box;
}

Result<GoalGanLabelOptions> GoalGanLabelOptions::FromConfig(const Config& config) {
  SSC_ASSIGN_OR_RETURN(GoalGanLabelOptions o, GoalGanLabelKeys().Read(config));
  if (!(o.r_min < o.r_max))
    return InvalidArgument(fmt::format("goal_gan.r_min {} must be below goal_gan.r_max {}", o.r_min, o.r_max));
  return o;
}

bool GoalGanLabelOptions::Intermediate(int successes) const {
  SSC_CHECK_GE(successes, 0);
  SSC_CHECK_LE(successes, attempts);
  const double rate = static_cast<double>(successes) / static_cast<double>(attempts);
  return r_min < rate && rate < r_max;
}

namespace {
const GoalGanConfig& CheckedGan(const GoalGanConfig& c) {
  SSC_CHECK_GE(c.goal_dim, 1);
  SSC_CHECK_EQ(static_cast<int>(c.low.size()), c.goal_dim);
  SSC_CHECK_EQ(static_cast<int>(c.high.size()), c.goal_dim);
  return c;
}
}  // namespace

GoalGanGenerator::GoalGanGenerator(const GoalGanConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(CheckedGan(config)),
      mlp_(store, prefix, {config.goal_dim, config.generator_hidden, config.goal_dim, Activation::kLeakyRelu}) {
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
    : goal_dim_(CheckedGan(config).goal_dim),
      mlp_(store, prefix, {config.goal_dim, config.discriminator_hidden, 1, Activation::kLeakyRelu}) {
  for (int i = 0; i < config.goal_dim; ++i) {
    const float lo = config.low[static_cast<size_t>(i)], hi = config.high[static_cast<size_t>(i)];
    inv_half_range_.push_back(2.f / (hi - lo));
    neg_mid_.push_back(-0.5f * (lo + hi));
  }
}

Tensor GoalGanDiscriminator::Score(Graph& g, Tensor goal) const {
  const Tensor unit = (goal + g.Constant({goal_dim_}, neg_mid_)) * g.Constant({goal_dim_}, inv_half_range_);
  return mlp_.Forward(g, unit);
}

ConditioningNet::ConditioningNet(const ResNetConfig& config, nn::ParamStore& store, const std::string& prefix)
    : torso_(store, prefix, config) {}

Tensor ConditioningNet::Features(Graph& g, int64_t n, std::span<const uint8_t> obs) const {
  const ResNetConfig& c = torso_.config();
  return torso_.Forward(g, ImageInput(g, obs, n, c.height, c.width, c.in_channels));
}

}  // namespace ssc::models
