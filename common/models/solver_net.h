// The solver agent's network (paper appendix A): ResNet torso over the uint8 observation,
// a linear goal embedding, an LSTM core whose state is zeroed at episode starts, and policy
// and value MLP heads.
//
//   obs uint8 HWC / 255 -> ResNetTorso -> [torso] ---------------------+
//                                                                      concat -> LSTM(lstm) -> policy MLP -> A logits
//   goal [G] -> affine [low, high] -> [-1, 1] -> linear(goal_embed) -> relu +                     +-> value MLP -> 1
//
// The goal normalisation is a fixed transform from the env's goal bounds (not a parameter,
// so the layout hash does not depend on the bounds): raw goals (location2d: [0, 16]) would
// otherwise feed the embedding inputs ~10x larger than the image features'.
// The recurrent state travels as one float vector per environment: [h (lstm), c (lstm)].
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/models/layers.h"
#include "common/nn/nn.h"

namespace ssc::models {

struct SolverNetConfig {
  // Observation and task facts (from the environment spec).
  int height = 72, width = 96, channels_in = 3;
  int num_actions = 1;
  int goal_dim = 1;
  // Goal bounds per dimension (env::EnvSpec::goal): goals are mapped affinely from
  // [goal_low, goal_high] to [-1, 1] before the embedding. Paper() sets [-1, 1] (identity).
  std::vector<float> goal_low = {-1.f}, goal_high = {1.f};
  // Network sizes (config keys solver.*, solver_net_keys.cc; the paper's values are the
  // defaults).
  std::vector<int> channels = {16, 32, 32};
  int blocks = 2;
  int torso = 256;
  int goal_embed = 64;
  int lstm = 256;
  int policy_hidden = 64;
  int value_hidden = 128;

  // Paper sizes for the given observation/task shape; goal bounds [-1, 1] per dimension.
  static SolverNetConfig Paper(int height, int width, int channels_in, int num_actions, int goal_dim);
  // Sizes from the config's solver.* keys; shapes and goal bounds (goal_low/goal_high, one
  // per goal dimension) from the env. Errors name the bad key.
  static Result<SolverNetConfig> FromConfig(const Config& config, int height, int width, int channels_in,
                                            int num_actions, int goal_dim, std::span<const float> goal_low,
                                            std::span<const float> goal_high);
  // Shapes positive, goal bounds finite with low < high, at least one ResNet section, and the
  // sizes within their solver.* ranges (a struct built in code is checked against the same
  // table as a config); the error names the first bad field.
  Status Validate() const;
  int state_size() const { return 2 * lstm; }
};

// The solver.* keys (solver_net_keys.cc).
const ConfigTable<SolverNetConfig>& SolverNetKeys();

class SolverNet {
 public:
  // Registers all parameters in `store` under `prefix` ("solver/..."). The store must outlive
  // the net; call store.Initialize(seed) after constructing every model of that store.
  SolverNet(const SolverNetConfig& config, nn::ParamStore& store, const std::string& prefix = "solver");

  const SolverNetConfig& config() const { return config_; }
  int state_size() const { return config_.state_size(); }
  int64_t frame_size() const { return int64_t{config_.height} * config_.width * config_.channels_in; }

  // --- Actor: one batched inference step, no gradients. ---
  // obs            uint8 [B, H, W, C]
  // goal           [B, G]
  // state_in       [B, 2*lstm]  (h then c, per environment)
  // episode_start  [B]          nonzero: this env starts an episode, its state is zeroed first
  // -> logits      [B, A]
  //    value       [B]
  //    state_out   [B, 2*lstm]  may be the same buffer as state_in (updated in place)
  // Writes only into the caller's buffers. Uses the net's own graph, whose memory is reused:
  // after the first call with a given B this code allocates nothing. Known exception: Eigen's
  // GEMM allocates its packing buffers on the heap when they exceed its stack limit (128 KB):
  // at paper sizes 3 small mallocs per call (torso linear, LSTM input and recurrent
  // products), and nn's 2-thread conv split creates threads per call. Not thread-safe (one SolverNet
  // per thread); the parameters are read from the store at each call, so a newly loaded
  // snapshot takes effect at the next step.
  void Step(int batch, std::span<const uint8_t> obs, std::span<const float> goal, std::span<const float> state_in,
            std::span<const uint8_t> episode_start, std::span<float> logits, std::span<float> value,
            std::span<float> state_out);

  // --- Learner: the training unroll, as graph nodes in the caller's graph. ---
  struct UnrollOutputs {
    nn::Tensor logits;       // [T+1, B, A]
    nn::Tensor values;       // [T+1, B]
    nn::Tensor final_state;  // [B, 2*lstm] after step T (h then c)
  };
  // obs            uint8 [T+1, B, H, W, C] (time-major, one trajectory per column b)
  // goals          [T+1, B, G]
  // episode_start  [T+1, B]   nonzero: the state is zeroed before step t of column b
  // initial_state  [B, 2*lstm] (the actor's state before step 0)
  // The CNN runs once over all (T+1)*B frames as one batch; the LSTM loops over time. With
  // gradients enabled on `g`, Backward on a loss built from the outputs fills store.grads().
  UnrollOutputs Unroll(nn::Graph& g, int time_steps_plus_one, int batch, std::span<const uint8_t> obs,
                       std::span<const float> goals, std::span<const uint8_t> episode_start,
                       std::span<const float> initial_state) const;
  // Same, with the goals given as a graph tensor [(T+1)*B, G] (gradient checks w.r.t. goals).
  UnrollOutputs Unroll(nn::Graph& g, int time_steps_plus_one, int batch, std::span<const uint8_t> obs,
                       nn::Tensor goals, std::span<const uint8_t> episode_start,
                       std::span<const float> initial_state) const;

  // The recurrent part alone, from features [T1*B, torso + goal_embed] (what the torso and
  // goal embedding produce): for benchmarks and tests of the core.
  UnrollOutputs UnrollFromFeatures(nn::Graph& g, int time_steps_plus_one, int batch, nn::Tensor features,
                                   std::span<const uint8_t> episode_start, std::span<const float> initial_state) const;
  int feature_size() const { return config_.torso + config_.goal_embed; }

  // Forward FLOPs (2 x multiply-adds) of convolutions and linear layers for one frame,
  // including the LSTM and heads (for the benchmark's GFLOP/s figure).
  double ForwardFlopsPerFrame() const;
  const ResNetTorso& torso() const { return torso_; }

 private:
  // Core + heads over features [rows = T1*B, torso + goal_embed] -> (logits, values, state).
  UnrollOutputs Core(nn::Graph& g, int t1, int batch, nn::Tensor features, std::span<const uint8_t> episode_start,
                     nn::Tensor h, nn::Tensor c) const;
  nn::Tensor Features(nn::Graph& g, nn::Tensor image, nn::Tensor goals) const;
  // goals [N, G] in [goal_low, goal_high] -> goals * goal_scale_ + goal_offset_ in [-1, 1].
  nn::Tensor NormalizeGoals(nn::Graph& g, nn::Tensor goals) const;

  SolverNetConfig config_;
  nn::ParamStore* store_;
  ResNetTorso torso_;
  Dense goal_embed_;
  std::vector<float> goal_scale_, goal_offset_;  // the fixed goal normalisation, [G] each
  int lstm_w_ = -1, lstm_b_ = -1;
  Mlp policy_, value_;
  nn::Graph step_graph_;  // Step()'s reusable graph
};

}  // namespace ssc::models
