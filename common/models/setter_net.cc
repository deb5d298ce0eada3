#include "common/models/setter_net.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

namespace ssc::models {

float SampleFeasibility(Rng& rng, double power) {
  const double u = power == 1.0 ? rng.Uniform() : std::pow(rng.Uniform(), 1.0 / power);
  return static_cast<float>(1e-6 + (1.0 - 2e-6) * u);
}

int SetterNetConfig::feature_dim() const {
  switch (conditioning) {
    case SetterConditioningKind::kNone: return 0;
    case SetterConditioningKind::kResize4: return conditioning_size;
    case SetterConditioningKind::kResnet: return resnet.torso;
  }
  return 0;
}

int64_t SetterNetConfig::observation_size() const {
  if (conditioning != SetterConditioningKind::kResnet) return 0;
  return static_cast<int64_t>(resnet.height) * resnet.width * resnet.in_channels;
}

std::string SetterNetConfig::ParamsModel() const {
  std::string box;
  for (size_t i = 0; i < flow.low.size(); ++i)
    box += fmt::format("{}{:.9g}:{:.9g}", i == 0 ? "" : ",", static_cast<double>(flow.low[i]),
                       static_cast<double>(flow.high[i]));
  return "setter " + flow.ConstantsText() + " goal_box=" + box;
}

Result<SetterNetConfig> SetterNetConfig::FromConfig(const Config& config, const SetterEnvSpec& spec) {
  // The ResNet's sizes are read whatever the kind; only resnet uses them.
  SSC_ASSIGN_OR_RETURN(SetterNetConfig c, SetterNetKeys().Read(config));
  if (c.conditioning == SetterConditioningKind::kResize4) c.conditioning_size = spec.conditioning_size;
  if (c.conditioning == SetterConditioningKind::kResnet) {
    c.resnet.height = spec.obs_height;
    c.resnet.width = spec.obs_width;
    c.resnet.in_channels = spec.obs_channels;
  }
  SSC_ASSIGN_OR_RETURN(c.flow, RealNvpConfig::FromConfig(config, spec.goal_low, spec.goal_high, c.feature_dim()));
  SSC_RETURN_IF_ERROR(c.Validate());
  return c;
}

Status SetterNetConfig::Validate() const {
  if (conditioning == SetterConditioningKind::kResize4 && conditioning_size < 1)
    return InvalidArgument("setter.conditioning resize4 needs a conditioning size >= 1, got " +
                           std::to_string(conditioning_size));
  if (conditioning == SetterConditioningKind::kResnet) {
    if (resnet.height < 1 || resnet.width < 1 || resnet.in_channels < 1)
      return InvalidArgument("setter.conditioning resnet needs an observation shape, got " +
                             std::to_string(resnet.height) + "x" + std::to_string(resnet.width) + "x" +
                             std::to_string(resnet.in_channels));
    if (resnet.channels.empty()) return InvalidArgument("setter.conditioning_channels is empty");
  }
  SSC_RETURN_IF_ERROR(SetterNetKeys().Check(*this));
  if (flow.feature_dim != feature_dim())
    return InvalidArgument("setter flow feature_dim " + std::to_string(flow.feature_dim) + " != conditioning width " +
                           std::to_string(feature_dim()));
  return flow.Validate().WithContext("setter flow config");
}

namespace {
const SetterNetConfig& Checked(const SetterNetConfig& c) {
  const Status s = c.Validate();
  SSC_CHECK_MSG(s.ok(), s.message());
  return c;
}
}  // namespace

SetterFeatures::SetterFeatures(const SetterNetConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(Checked(config)), dim_(config.feature_dim()) {
  if (config.conditioning == SetterConditioningKind::kResnet)
    net_ = std::make_unique<ConditioningNet>(config.resnet, store, prefix);
}

nn::Tensor SetterFeatures::Compute(nn::Graph& g, int64_t n, std::span<const float> floats,
                                   std::span<const uint8_t> observations) const {
  switch (config_.conditioning) {
    case SetterConditioningKind::kNone: return {};
    case SetterConditioningKind::kResize4: {
      SSC_CHECK_MSG(static_cast<int64_t>(floats.size()) == n * config_.conditioning_size,
                    "setter conditioning has " + std::to_string(floats.size()) + " floats, expected " +
                        std::to_string(n * config_.conditioning_size));
      return g.Constant({n, config_.conditioning_size}, floats);
    }
    case SetterConditioningKind::kResnet: return net_->Features(g, n, observations);
  }
  return {};
}

SetterNet::SetterNet(const SetterNetConfig& config)
    : config_(Checked(config)), features_(config, store_), flow_(config.flow, store_, "setter") {
  z_.resize(static_cast<size_t>(config.goal_dim()));
}

Status SetterNet::Load(std::span<const float> blob, uint64_t layout_hash) {
  return store_.LoadSnapshot(blob, layout_hash).WithContext("setter parameters");
}

float SetterNet::Generate(float f, std::span<const float> z, std::span<const float> conditioning_floats,
                          std::span<const uint8_t> first_observation, std::span<float> goal_out) {
  const int d = config_.goal_dim();
  SSC_CHECK_EQ(static_cast<int>(z.size()), d);
  SSC_CHECK_EQ(static_cast<int>(goal_out.size()), d);
  SSC_CHECK_MSG(f > 0.f && f < 1.f, "setter feasibility must be in (0, 1), got " + std::to_string(f));
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const nn::Tensor features = features_.Compute(graph_, 1, conditioning_floats, first_observation);
  const std::vector<float> fv = {f};
  const auto out = flow_.Generate(graph_, graph_.Constant({1, d}, z), graph_.Constant({1, 1}, fv), features);
  for (int i = 0; i < d; ++i) goal_out[static_cast<size_t>(i)] = out.value.data()[i];
  return out.log_prob.item();
}

void SetterNet::Sample(float f, std::span<const float> conditioning_floats, std::span<const uint8_t> first_observation,
                       Rng& rng, std::span<float> goal_out) {
  for (float& v : z_) v = static_cast<float>(rng.Normal());
  Generate(f, z_, conditioning_floats, first_observation, goal_out);
}

}  // namespace ssc::models
