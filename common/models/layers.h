// Building blocks shared by the paper's models (appendix A): dense layers, MLPs, highway
// networks, the ResNet torso, and the uint8 image input. Every block registers its
// parameters in a caller's ParamStore under a name prefix at construction and builds graph
// nodes on demand: the same object serves training (gradients on) and inference (NoGrad).
// A block keeps a pointer to its store, which must outlive it.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "common/nn/nn.h"

namespace ssc::models {

enum class Activation { kNone, kRelu, kLeakyRelu, kTanh };
// tf.nn.leaky_relu's default slope (the paper's networks are TensorFlow/Sonnet).
inline constexpr float kLeakySlope = 0.2f;

nn::Tensor Activate(nn::Tensor x, Activation act);

// y = x W + b, W [in, out]; default init W ~ U(+-1/sqrt(in)), b = 0 (Sonnet's bias init).
class Dense {
 public:
  Dense() = default;
  Dense(nn::ParamStore& store, const std::string& name, int in, int out,
        nn::Init w_init = nn::Init::UniformFanIn(), nn::Init b_init = nn::Init::Zeros());
  nn::Tensor Forward(nn::Graph& g, nn::Tensor x) const;
  int in() const { return in_; }
  int out() const { return out_; }
  int w_index() const { return w_; }
  int b_index() const { return b_; }

 private:
  nn::ParamStore* store_ = nullptr;
  int w_ = -1, b_ = -1, in_ = 0, out_ = 0;
};

// Hidden layers with `act` after each, then a linear output (no activation).
struct MlpConfig {
  int input = 0;
  std::vector<int> hidden;
  int output = 1;
  Activation act = Activation::kLeakyRelu;
};
class Mlp {
 public:
  Mlp() = default;
  Mlp(nn::ParamStore& store, const std::string& prefix, const MlpConfig& config);
  nn::Tensor Forward(nn::Graph& g, nn::Tensor x) const;  // [N, input] -> [N, output]
  const MlpConfig& config() const { return config_; }
  // Parameter indices of this MLP in its store (for clipping, freezing, counting).
  std::vector<int> ParamIndices() const;

 private:
  MlpConfig config_;
  std::vector<Dense> layers_;
};

// Highway network (Srivastava et al. 2015) as in the authors' setter: a linear layer to
// `hidden`, `layers` highway blocks y = x + (tanh(a) - x) * sigmoid(b) with [a, b] from one
// linear layer of width 2*hidden, then a linear output.
class Highway {
 public:
  Highway() = default;
  Highway(nn::ParamStore& store, const std::string& prefix, int input, int hidden, int layers, int output,
          nn::Init out_w_init, nn::Init out_b_init);
  nn::Tensor Forward(nn::Graph& g, nn::Tensor x) const;

 private:
  int hidden_ = 0;
  Dense in_;
  std::vector<Dense> gates_;
  Dense out_;
};

// The solver's vision stack (appendix A), also the setter/judge conditioning network:
// per section conv3x3 (stride 1) -> maxpool 3x3/2 (pad 1) -> `blocks` x [relu, conv, relu,
// conv] + skip; then relu, flatten, linear to `torso`, relu. NHWC float input in [0, 1].
struct ResNetConfig {
  int height = 72, width = 96, in_channels = 3;
  std::vector<int> channels = {16, 32, 32};
  int blocks = 2;
  int torso = 256;
};
class ResNetTorso {
 public:
  ResNetTorso() = default;
  ResNetTorso(nn::ParamStore& store, const std::string& prefix, const ResNetConfig& config);
  // x [N, H, W, C] float -> [N, torso].
  nn::Tensor Forward(nn::Graph& g, nn::Tensor x) const;
  const ResNetConfig& config() const { return config_; }
  // Spatial size after the three pools, and the flattened width the linear layer sees.
  int flat_size() const { return flat_; }
  // Multiply-adds x 2 of the convolutions and the linear layer for one frame (forward).
  double ForwardFlopsPerFrame() const;

 private:
  struct Section {
    int conv_w = -1, conv_b = -1;
    std::vector<int> res;  // 4 indices per block: w1, b1, w2, b2
  };
  ResNetConfig config_;
  nn::ParamStore* store_ = nullptr;
  std::vector<Section> sections_;
  Dense linear_;
  int flat_ = 0;
};

// A graph input [n, h, w, c] holding `pixels` (uint8 HWC frames, n*h*w*c of them) / 255.
nn::Tensor ImageInput(nn::Graph& g, std::span<const uint8_t> pixels, int64_t n, int h, int w, int c);

// Column selection and its inverse, for couplings over index subsets (contiguous runs
// become one slice).
nn::Tensor SelectColumns(nn::Tensor x, std::span<const int> columns);
// Rebuilds [N, a + b] from the columns `a` (at positions a_cols) and `b` (at b_cols); the two
// position lists partition 0..a+b-1.
nn::Tensor MergeColumns(nn::Tensor a, std::span<const int> a_cols, nn::Tensor b, std::span<const int> b_cols);

}  // namespace ssc::models
