#include "common/models/solver_net.h"

#include "common/models/extra_ops.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace ssc::models {

using nn::Graph;
using nn::Tensor;

SolverNetConfig SolverNetConfig::Paper(int height, int width, int channels_in, int num_actions, int goal_dim) {
  SolverNetConfig c;
  c.height = height;
  c.width = width;
  c.channels_in = channels_in;
  c.num_actions = num_actions;
  c.goal_dim = goal_dim;
  c.goal_low.assign(static_cast<size_t>(std::max(goal_dim, 0)), -1.f);
  c.goal_high.assign(static_cast<size_t>(std::max(goal_dim, 0)), 1.f);
  return c;
}

Result<SolverNetConfig> SolverNetConfig::FromConfig(const Config& config, int height, int width, int channels_in,
                                                    int num_actions, int goal_dim, std::span<const float> goal_low,
                                                    std::span<const float> goal_high) {
  SolverNetConfig c = Paper(height, width, channels_in, num_actions, goal_dim);
  c.goal_low.assign(goal_low.begin(), goal_low.end());
  c.goal_high.assign(goal_high.begin(), goal_high.end());
  SSC_RETURN_IF_ERROR(SolverNetKeys().ReadInto(config, c));
  SSC_RETURN_IF_ERROR(c.Validate().WithContext("solver network config"));
  return c;
}

Status SolverNetConfig::Validate() const {
  auto positive = [](const char* name, int64_t v) -> Status {
    if (v > 0) return Status::Ok();
    return InvalidArgument(std::string(name) + " must be positive, got " + std::to_string(v));
  };
  SSC_RETURN_IF_ERROR(positive("observation height", height));
  SSC_RETURN_IF_ERROR(positive("observation width", width));
  SSC_RETURN_IF_ERROR(positive("observation channels", channels_in));
  SSC_RETURN_IF_ERROR(positive("number of actions", num_actions));
  SSC_RETURN_IF_ERROR(positive("goal dimension", goal_dim));
  if (static_cast<int64_t>(goal_low.size()) != goal_dim || static_cast<int64_t>(goal_high.size()) != goal_dim) {
    return InvalidArgument("goal bounds have " + std::to_string(goal_low.size()) + " low and " +
                           std::to_string(goal_high.size()) + " high values for goal dimension " +
                           std::to_string(goal_dim));
  }
  for (size_t i = 0; i < goal_low.size(); ++i) {
    if (!(std::isfinite(goal_low[i]) && std::isfinite(goal_high[i]) && goal_low[i] < goal_high[i])) {
      return InvalidArgument("goal bounds of dimension " + std::to_string(i) + " must be finite with low < high, got [" +
                             std::to_string(goal_low[i]) + ", " + std::to_string(goal_high[i]) + "]");
    }
  }
  if (channels.empty()) return InvalidArgument("solver.channels must list at least one section");
  return SolverNetKeys().Check(*this);
}

namespace {
const SolverNetConfig& Checked(const SolverNetConfig& c) {
  const Status s = c.Validate();
  SSC_CHECK_MSG(s.ok(), s.message());
  return c;
}
ResNetConfig TorsoConfig(const SolverNetConfig& c) {
  return ResNetConfig{c.height, c.width, c.channels_in, c.channels, c.blocks, c.torso};
}
}  // namespace

SolverNet::SolverNet(const SolverNetConfig& config, nn::ParamStore& store, const std::string& prefix)
    : config_(Checked(config)),
      store_(&store),
      torso_(store, prefix + "/torso", TorsoConfig(config)),
      goal_embed_(store, prefix + "/goal_embed", config.goal_dim, config.goal_embed) {
  const int in = config.torso + config.goal_embed;
  lstm_w_ = store.Add(prefix + "/lstm/w", {in + config.lstm, 4 * config.lstm});
  lstm_b_ = store.Add(prefix + "/lstm/b", {4 * config.lstm}, nn::Init::LstmBias());
  policy_ = Mlp(store, prefix + "/policy", {config.lstm, {config.policy_hidden}, config.num_actions, Activation::kRelu});
  value_ = Mlp(store, prefix + "/value", {config.lstm, {config.value_hidden}, 1, Activation::kRelu});
  // (g - low) * 2 / (high - low) - 1 = g * scale + offset.
  for (int i = 0; i < config.goal_dim; ++i) {
    const float low = config.goal_low[static_cast<size_t>(i)], high = config.goal_high[static_cast<size_t>(i)];
    const float scale = 2.f / (high - low);
    goal_scale_.push_back(scale);
    goal_offset_.push_back(-1.f - low * scale);
  }
}

Tensor SolverNet::NormalizeGoals(Graph& g, Tensor goals) const {
  const Tensor scale = g.Constant({config_.goal_dim}, goal_scale_);
  const Tensor offset = g.Constant({config_.goal_dim}, goal_offset_);
  return goals * scale + offset;
}

Tensor SolverNet::Features(Graph& g, Tensor image, Tensor goals) const {
  const Tensor vision = torso_.Forward(g, image);
  const Tensor goal = nn::Relu(goal_embed_.Forward(g, NormalizeGoals(g, goals)));
  return nn::Concat({vision, goal}, -1);
}

SolverNet::UnrollOutputs SolverNet::Core(Graph& g, int t1, int batch, Tensor features,
                                         std::span<const uint8_t> episode_start, Tensor h, Tensor c) const {
  // The LSTM weight is [x rows; h rows] x 4H (gates i, f, g, o), as nn::LstmCell's. The
  // input projection of all T1*B rows is one large GEMM up front; the recurrence runs as one
  // fused op (extra_ops.h) whose backward also batches the recurrent weight gradient.
  const int in = feature_size(), hidden = config_.lstm;
  const Tensor w = g.Param(*store_, lstm_w_);
  const Tensor gates_x = nn::Linear(features, nn::Slice(w, 0, 0, in), g.Param(*store_, lstm_b_));  // [T1*B, 4H]
  const LstmSequenceOutputs seq = LstmSequence(gates_x, nn::Slice(w, 0, in, hidden), h, c, t1, episode_start);
  const Tensor core = seq.h;  // [T1*B, lstm]
  UnrollOutputs out;
  out.logits = nn::Reshape(policy_.Forward(g, core), {t1, batch, config_.num_actions});
  out.values = nn::Reshape(value_.Forward(g, core), {t1, batch});
  out.final_state = nn::Concat({seq.h_last, seq.c_last}, -1);
  return out;
}

SolverNet::UnrollOutputs SolverNet::Unroll(Graph& g, int t1, int batch, std::span<const uint8_t> obs,
                                           std::span<const float> goals, std::span<const uint8_t> episode_start,
                                           std::span<const float> initial_state) const {
  const int64_t rows = int64_t{t1} * batch;
  SSC_CHECK_MSG(static_cast<int64_t>(goals.size()) == rows * config_.goal_dim,
                "unroll goals: " + std::to_string(goals.size()) + " floats, expected " +
                    std::to_string(rows * config_.goal_dim));
  const Tensor goal_tensor = g.Constant({rows, config_.goal_dim}, goals);
  return Unroll(g, t1, batch, obs, goal_tensor, episode_start, initial_state);
}

SolverNet::UnrollOutputs SolverNet::Unroll(Graph& g, int t1, int batch, std::span<const uint8_t> obs, Tensor goals,
                                           std::span<const uint8_t> episode_start,
                                           std::span<const float> initial_state) const {
  SSC_CHECK_GT(t1, 0);
  SSC_CHECK_GT(batch, 0);
  const int64_t rows = int64_t{t1} * batch;
  SSC_CHECK_MSG(goals.shape() == (nn::Shape{rows, config_.goal_dim}),
                "unroll goals " + goals.shape().ToString() + ", expected [" + std::to_string(rows) + "," +
                    std::to_string(config_.goal_dim) + "]");
  SSC_CHECK_MSG(static_cast<int64_t>(episode_start.size()) == rows,
                "unroll episode_start: " + std::to_string(episode_start.size()) + " flags, expected " +
                    std::to_string(rows));
  const Tensor image = ImageInput(g, obs, rows, config_.height, config_.width, config_.channels_in);
  return UnrollFromFeatures(g, t1, batch, Features(g, image, goals), episode_start, initial_state);
}

SolverNet::UnrollOutputs SolverNet::UnrollFromFeatures(Graph& g, int t1, int batch, Tensor features,
                                                       std::span<const uint8_t> episode_start,
                                                       std::span<const float> initial_state) const {
  const int lstm = config_.lstm;
  SSC_CHECK_MSG(features.shape() == (nn::Shape{int64_t{t1} * batch, feature_size()}),
                "unroll features " + features.shape().ToString() + " for T+1 = " + std::to_string(t1) +
                    ", B = " + std::to_string(batch));
  SSC_CHECK_MSG(static_cast<int64_t>(episode_start.size()) == int64_t{t1} * batch,
                "unroll episode_start: " + std::to_string(episode_start.size()) + " flags, expected " +
                    std::to_string(int64_t{t1} * batch));
  SSC_CHECK_MSG(static_cast<int64_t>(initial_state.size()) == int64_t{batch} * 2 * lstm,
                "unroll initial state: " + std::to_string(initial_state.size()) + " floats, expected " +
                    std::to_string(int64_t{batch} * 2 * lstm));
  const Tensor state = g.Constant({batch, 2 * lstm}, initial_state);
  return Core(g, t1, batch, features, episode_start, nn::Slice(state, -1, 0, lstm), nn::Slice(state, -1, lstm, lstm));
}

void SolverNet::Step(int batch, std::span<const uint8_t> obs, std::span<const float> goal,
                     std::span<const float> state_in, std::span<const uint8_t> episode_start, std::span<float> logits,
                     std::span<float> value, std::span<float> state_out) {
  SSC_CHECK_GT(batch, 0);
  const size_t b = static_cast<size_t>(batch);
  const size_t lstm = static_cast<size_t>(config_.lstm);
  SSC_CHECK_EQ(goal.size(), b * static_cast<size_t>(config_.goal_dim));
  SSC_CHECK_EQ(state_in.size(), b * 2 * lstm);
  SSC_CHECK_EQ(episode_start.size(), b);
  SSC_CHECK_EQ(logits.size(), b * static_cast<size_t>(config_.num_actions));
  SSC_CHECK_EQ(value.size(), b);
  SSC_CHECK_EQ(state_out.size(), b * 2 * lstm);
  Graph& g = step_graph_;
  g.Reset();
  nn::NoGradGuard no_grad(g);
  const Tensor image = ImageInput(g, obs, batch, config_.height, config_.width, config_.channels_in);
  const Tensor goals = g.Input({batch, config_.goal_dim});
  std::copy(goal.begin(), goal.end(), goals.data());
  // The state split into h and c, zeroed where an episode starts.
  const Tensor h = g.Input({batch, config_.lstm});
  const Tensor c = g.Input({batch, config_.lstm});
  for (size_t i = 0; i < b; ++i) {
    const bool start = episode_start[i] != 0;
    const float* src = state_in.data() + i * 2 * lstm;
    float* hd = h.data() + i * lstm;
    float* cd = c.data() + i * lstm;
    if (start) {
      std::fill(hd, hd + lstm, 0.f);
      std::fill(cd, cd + lstm, 0.f);
    } else {
      std::copy(src, src + lstm, hd);
      std::copy(src + lstm, src + 2 * lstm, cd);
    }
  }
  const UnrollOutputs out = Core(g, 1, batch, Features(g, image, goals), {}, h, c);
  std::copy(out.logits.data(), out.logits.data() + logits.size(), logits.begin());
  std::copy(out.values.data(), out.values.data() + value.size(), value.begin());
  std::copy(out.final_state.data(), out.final_state.data() + state_out.size(), state_out.begin());
}

double SolverNet::ForwardFlopsPerFrame() const {
  const double in = config_.torso + config_.goal_embed;
  const double lstm = 2.0 * (in + config_.lstm) * 4 * config_.lstm;
  const double heads = 2.0 * config_.lstm * (config_.policy_hidden + config_.value_hidden) +
                       2.0 * (config_.policy_hidden * config_.num_actions + config_.value_hidden);
  return torso_.ForwardFlopsPerFrame() + 2.0 * config_.goal_dim * config_.goal_embed + lstm + heads;
}

}  // namespace ssc::models
