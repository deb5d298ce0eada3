#include "common/models/real_nvp.h"

#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/models/extra_ops.h"

namespace ssc::models {

using nn::Graph;
using nn::Tensor;

Result<RealNvpConfig> RealNvpConfig::FromConfig(const Config& config, std::vector<float> low, std::vector<float> high,
                                                int feature_dim) {
  RealNvpConfig c;
  c.goal_dim = static_cast<int>(low.size());
  c.low = std::move(low);
  c.high = std::move(high);
  c.feature_dim = feature_dim;
  SSC_RETURN_IF_ERROR(RealNvpKeys().ReadInto(config, c));
  SSC_RETURN_IF_ERROR(c.Validate().WithContext("setter flow config"));
  return c;
}

std::string RealNvpConfig::ConstantsText() const {
  return fmt::format("setter.edge_margin={:.9g} setter.feature_scale={:.9g}", static_cast<double>(edge_margin),
                     static_cast<double>(feature_scale));
}

Status RealNvpConfig::Validate() const {
  if (goal_dim < 1 || goal_dim > 8) return InvalidArgument("goal dimension must be in 1..8, got " + std::to_string(goal_dim));
  if (static_cast<int>(low.size()) != goal_dim || static_cast<int>(high.size()) != goal_dim)
    return InvalidArgument("goal bounds have " + std::to_string(low.size()) + "/" + std::to_string(high.size()) +
                           " entries for goal dimension " + std::to_string(goal_dim));
  for (int i = 0; i < goal_dim; ++i)
    if (!(low[static_cast<size_t>(i)] < high[static_cast<size_t>(i)]) || !std::isfinite(low[static_cast<size_t>(i)]) ||
        !std::isfinite(high[static_cast<size_t>(i)]))
      return InvalidArgument("goal bound " + std::to_string(i) + " is not a finite low < high");
  if (feature_dim < 0) return InvalidArgument("feature_dim must be >= 0");
  if (!(min_scale > 0.f)) return InvalidArgument("min_scale must be > 0");
  return RealNvpKeys().Check(*this);
}

namespace {
const RealNvpConfig& Checked(const RealNvpConfig& c) {
  const Status s = c.Validate();
  SSC_CHECK_MSG(s.ok(), s.message());
  return c;
}
std::vector<int> Range(int begin, int end) {
  std::vector<int> v;
  for (int i = begin; i < end; ++i) v.push_back(i);
  return v;
}
constexpr float kTwoOverPi = static_cast<float>(2.0 / std::numbers::pi);
constexpr float kCondClip = 8.f;
Tensor SoftClip(Tensor x) { return x / nn::Sqrt(nn::Square(x) * (1.f / (kCondClip * kCondClip)) + 1.f); }
}  // namespace

RealNvp::RealNvp(const RealNvpConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(Checked(config)) {
  const int d = config.goal_dim, half = d / 2;
  std::vector<std::pair<std::vector<int>, std::vector<int>>> splits;
  std::vector<int> even, odd;
  for (int i = 0; i < d; ++i) (i % 2 == 0 ? even : odd).push_back(i);
  splits.emplace_back(Range(0, half), Range(half, d));  // left -> right
  splits.emplace_back(Range(half, d), Range(0, half));  // right -> left
  splits.emplace_back(even, odd);                       // interlaced
  const int cond_width = 1 + config.feature_dim;
  // The scale starts at 1: bias = softplus^-1(1 - min_scale); small output weights make
  // every coupling start near the identity.
  const float scale_bias = std::log(std::expm1(1.f - config.min_scale));
  for (int b = 0; b < config.blocks; ++b) {
    for (size_t k = 0; k < splits.size(); ++k) {
      const auto& [cond, trans] = splits[k];
      if (trans.empty()) continue;
      const std::string p = prefix + "/b" + std::to_string(b) + "/c" + std::to_string(k);
      const int in = static_cast<int>(cond.size()) + cond_width, out = static_cast<int>(trans.size());
      Coupling c;
      c.cond = cond;
      c.trans = trans;
      c.scale = Highway(store, p + "/scale", in, config.hidden, config.highway_layers, out,
                        nn::Init::UniformFanIn(0.1f), nn::Init::Constant(scale_bias));
      c.shift = Highway(store, p + "/shift", in, config.hidden, config.highway_layers, out,
                        nn::Init::UniformFanIn(0.1f), nn::Init::Zeros());
      couplings_.push_back(std::move(c));
    }
  }
  for (int i = 0; i < d; ++i) {
    const float lo = config.low[static_cast<size_t>(i)], hi = config.high[static_cast<size_t>(i)];
    half_range_.push_back(0.5f * (hi - lo));
    mid_.push_back(0.5f * (hi + lo));
    log_half_range_sum_ += std::log(0.5f * (hi - lo));
  }
}

Tensor RealNvp::Conditioning(Graph& g, Tensor f, Tensor features, int64_t rows) const {
  SSC_CHECK_MSG(f.valid() && f.shape() == (nn::Shape{rows, 1}),
                "setter f must be [" + std::to_string(rows) + ",1], got " + (f.valid() ? f.shape().ToString() : "none"));
  if (config_.feature_dim == 0) {
    SSC_CHECK_MSG(!features.valid(), "setter configured without features was given features");
    return f;
  }
  SSC_CHECK_MSG(features.valid() && features.shape() == (nn::Shape{rows, config_.feature_dim}),
                "setter features must be [" + std::to_string(rows) + "," + std::to_string(config_.feature_dim) + "]");
  return nn::Concat({f, features * config_.feature_scale}, -1);
}

std::pair<Tensor, Tensor> RealNvp::ScaleShift(Graph& g, const Coupling& k, Tensor x, Tensor conditioning) const {
  // The networks see the conditioning coordinates soft-clipped, x / sqrt(1 + (x / c)^2) with
  // c = kCondClip: near a bound x reaches ~64 (edge_margin 0.01) and, fed raw, drove an
  // initial coupling's scale to ~0.08 and -log p of a corner goal to ~1e5; clipped, ~2.8e3.
  // Within |x| < 3 (the Gaussian bulk) the clip changes x by < 7%; a bounded atan input
  // instead cost the flow its heavy tails (coverage reached 1.04 instead of 1.31 of the
  // uniform 1.39 nats in the same steps; tests/unit/setter, measured).
  const Tensor in = k.cond.empty() ? conditioning : nn::Concat({SoftClip(SelectColumns(x, k.cond)), conditioning}, -1);
  const Tensor s = nn::Softplus(k.scale.Forward(g, in)) + config_.min_scale;
  return {s, k.shift.Forward(g, in)};
}

Tensor RealNvp::SquashLogDet(Graph& g, Tensor x) const {
  // d/dx (2/pi) atan(x) = (2/pi) / (1 + x^2); the affine map to the bounds adds
  // log(half range).
  const Tensor per_dim = nn::Neg(nn::Log(nn::Square(x) + 1.f));
  const float constant = static_cast<float>(config_.goal_dim) * std::log(kTwoOverPi) + log_half_range_sum_;
  return nn::SumLast(per_dim) + constant;
}

namespace {
Tensor BaseLogDensity(Tensor z) {
  const float constant = -0.5f * static_cast<float>(z.shape().last()) * std::log(2.f * std::numbers::pi_v<float>);
  return nn::SumLast(nn::Square(z)) * -0.5f + constant;
}
}  // namespace

RealNvp::Output RealNvp::Generate(Graph& g, Tensor z, Tensor f, Tensor features) const {
  SSC_CHECK_MSG(z.valid() && z.shape().rank() == 2 && z.dim(1) == config_.goal_dim,
                "setter latent must be [N," + std::to_string(config_.goal_dim) + "]");
  const Tensor cond = Conditioning(g, f, features, z.dim(0));
  Tensor x = z;
  Tensor log_det;
  for (const Coupling& k : couplings_) {
    const auto [s, m] = ScaleShift(g, k, x, cond);
    const Tensor xt = SelectColumns(x, k.trans) * s + m;
    x = k.cond.empty() ? xt : MergeColumns(SelectColumns(x, k.cond), k.cond, xt, k.trans);
    const Tensor ld = nn::SumLast(nn::Log(s));
    log_det = log_det.valid() ? log_det + ld : ld;
  }
  const Tensor squash = SquashLogDet(g, x);
  log_det = log_det.valid() ? log_det + squash : squash;
  const Tensor y = nn::Atan(x) * kTwoOverPi;
  const Tensor goal = y * g.Constant({config_.goal_dim}, half_range_) + g.Constant({config_.goal_dim}, mid_);
  return {goal, BaseLogDensity(z) - log_det};
}

RealNvp::Output RealNvp::Invert(Graph& g, Tensor goal, Tensor f, Tensor features) const {
  SSC_CHECK_MSG(goal.valid() && goal.shape().rank() == 2 && goal.dim(1) == config_.goal_dim,
                "setter goal must be [N," + std::to_string(config_.goal_dim) + "]");
  const Tensor cond = Conditioning(g, f, features, goal.dim(0));
  const Tensor y = nn::Clip((goal - g.Constant({config_.goal_dim}, mid_)) / g.Constant({config_.goal_dim}, half_range_),
                            -1.f + config_.edge_margin, 1.f - config_.edge_margin);
  Tensor x = Tan(y * (1.f / kTwoOverPi));
  Tensor log_det = SquashLogDet(g, x);
  for (auto it = couplings_.rbegin(); it != couplings_.rend(); ++it) {
    const Coupling& k = *it;
    const auto [s, m] = ScaleShift(g, k, x, cond);
    const Tensor xt = (SelectColumns(x, k.trans) - m) / s;
    x = k.cond.empty() ? xt : MergeColumns(SelectColumns(x, k.cond), k.cond, xt, k.trans);
    log_det = log_det + nn::SumLast(nn::Log(s));
  }
  return {x, BaseLogDensity(x) - log_det};
}

}  // namespace ssc::models
