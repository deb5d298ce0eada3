// The setter: a conditional RealNVP flow over goals (paper section 3.3 and appendix A; the
// authors' released building blocks). Maps a latent z ~ N(0, I_d) and a desired feasibility
// f (plus optional observation features) to a bounded goal g, with exact log-densities.
//
//   z --[block 1 .. block K: affine couplings]--> x --(2/pi) atan(x)--> y in (-1,1) --affine--> g in (low, high)
//
// Each block holds up to three affine couplings: over halves left->right (the right half
// is transformed, conditioned on the left), right->left, and an interlaced split (odd
// indices transformed, conditioned on even ones). A coupling transforms x_t <- x_t * s + m,
// with s = min_scale + softplus(.) and m from two separate highway networks (layers.h) of
// [clip(x_cond), f, feature_scale * features], clip(x) = x / sqrt(1 + (x/8)^2) (about x in
// the Gaussian bulk, bounded by 8 for goals on the bounds where x reaches ~64). Couplings that would transform no coordinate are
// left out, so for d = 1 each block is one affine map of x whose scale and shift depend only
// on the conditioning (still invertible, exact log-det).
//
// log p(g | f) = log N(z; 0, I) - sum over couplings of sum log s
//                - sum_d [log(2/pi) - log(1 + x_d^2)] - sum_d log((high_d - low_d) / 2).
//
// The outer eighth of the half-range (the row of cells along each wall of a 16-cell box)
// needs |x| > tan(7 pi / 16) = 5.03, where an initial flow (x ~ N(0, 1)) puts 5e-7 of its
// mass against 12.5% for the uniform law: coverage has to grow the flow's tails.
//
// Goals on the box's bounds: Invert clamps y = (g - mid) / half_range into
// [-(1 - edge_margin), 1 - edge_margin] before the tan. Achieved goals often lie exactly on a
// bound and the validity noise pushes them outward; with a clamp at 1e-6 of the half-range
// one such goal had x = tan(pi/2 (1 - 1e-6)) ~ 6.4e5 and -log p ~ 2e11 at initialisation.
// With edge_margin = 0.01, |x| <= 63.7 and an initial flow gives -log p ~ 2e3 per clamped
// coordinate (measured in tests/unit/setter). Generate is unchanged (onto the whole box);
// Generate and Invert are exact inverses, with exact log-densities, for every goal whose y lies
// inside the clamp; Invert of a goal in the margin returns z and log p of its clamped point.
#pragma once

#include <string>
#include <vector>

#include "common/base/config.h"
#include "common/base/config_table.h"
#include "common/models/layers.h"
#include "common/nn/nn.h"

namespace ssc::models {

struct RealNvpConfig {
  int goal_dim = 1;                  // d, 1..8
  std::vector<float> low, high;      // goal bounds per dimension (low < high)
  int feature_dim = 0;               // observation features beside f (0: f only)
  float feature_scale = 0.1f;        // setter.feature_scale (paper: 0.1 for the setter's visual input)
  int blocks = 3;                    // setter.blocks
  int hidden = 32;                   // setter.hidden (paper: 32 / 128 / 512)
  int highway_layers = 3;            // setter.highway_layers: between the in and out layers (paper: 3)
  float min_scale = 0.01f;           // s >= min_scale keeps every coupling invertible
  float edge_margin = 0.01f;         // setter.edge_margin: Invert clamps |y| to 1 - edge_margin

  // The keys above (RealNvpKeys) from the config; the rest from the env's goal space.
  static Result<RealNvpConfig> FromConfig(const Config& config, std::vector<float> low, std::vector<float> high,
                                          int feature_dim);
  // The goal box and dimension, then the keyed members against their ranges (the same table as
  // a config); the error names the first bad field.
  Status Validate() const;
  // The keys that change the density without changing the parameter layout, so the layout
  // hash does not see them: "setter.edge_margin=0.01 setter.feature_scale=0.1".
  // Parameters trained under other values are another density.
  std::string ConstantsText() const;
};

// The setter flow's setter.* keys (setter_net_keys.cc).
const ConfigTable<RealNvpConfig>& RealNvpKeys();

class RealNvp {
 public:
  RealNvp(const RealNvpConfig& config, nn::ParamStore& store, const std::string& prefix = "setter");

  struct Output {
    nn::Tensor value;     // Generate: the goal g [N, d]; Invert: the latent z [N, d]
    nn::Tensor log_prob;  // log p(g | f) [N, 1]
  };
  // g = S(z, f). z [N, d], f [N, 1], features [N, feature_dim] (omit when feature_dim = 0).
  // Differentiable w.r.t. parameters and all inputs (feasibility and coverage losses).
  Output Generate(nn::Graph& g, nn::Tensor z, nn::Tensor f, nn::Tensor features = {}) const;
  // z = S^-1(g, f) with log p(g | f) (validity loss). Goals are clamped to edge_margin of
  // the half-range inside the box (see the top of this file); in the margin and outside the
  // box the gradient w.r.t. g is zero.
  Output Invert(nn::Graph& g, nn::Tensor goal, nn::Tensor f, nn::Tensor features = {}) const;

  const RealNvpConfig& config() const { return config_; }
  int num_couplings() const { return static_cast<int>(couplings_.size()); }

 private:
  struct Coupling {
    std::vector<int> cond, trans;
    Highway scale, shift;
  };
  nn::Tensor Conditioning(nn::Graph& g, nn::Tensor f, nn::Tensor features, int64_t rows) const;
  // (s, m) of coupling k for the current x.
  std::pair<nn::Tensor, nn::Tensor> ScaleShift(nn::Graph& g, const Coupling& k, nn::Tensor x,
                                               nn::Tensor conditioning) const;
  // sum_d of the log-Jacobian of squash + affine at pre-squash x: [N, 1].
  nn::Tensor SquashLogDet(nn::Graph& g, nn::Tensor x) const;

  RealNvpConfig config_;
  std::vector<Coupling> couplings_;
  std::vector<float> half_range_, mid_;
  float log_half_range_sum_ = 0.f;
};

}  // namespace ssc::models
