#include "common/models/layers.h"

#include <algorithm>

namespace ssc::models {

using nn::Graph;
using nn::Init;
using nn::ParamStore;
using nn::Tensor;

Tensor Activate(Tensor x, Activation act) {
  switch (act) {
    case Activation::kNone: return x;
    case Activation::kRelu: return nn::Relu(x);
    case Activation::kLeakyRelu: return nn::LeakyRelu(x, kLeakySlope);
    case Activation::kTanh: return nn::Tanh(x);
  }
  SSC_CHECK_MSG(false, "unknown activation");
  return x;
}

Dense::Dense(ParamStore& store, const std::string& name, int in, int out, Init w_init, Init b_init)
    : store_(&store), in_(in), out_(out) {
  SSC_CHECK_GT(in, 0);
  SSC_CHECK_GT(out, 0);
  w_ = store.Add(name + "/w", {in, out}, w_init);
  b_ = store.Add(name + "/b", {out}, b_init);
}

Tensor Dense::Forward(Graph& g, Tensor x) const {
  SSC_CHECK_MSG(store_ != nullptr, "Dense used before construction");
  return nn::Linear(x, g.Param(*store_, w_), g.Param(*store_, b_));
}

Mlp::Mlp(ParamStore& store, const std::string& prefix, const MlpConfig& config) : config_(config) {
  int in = config.input;
  for (size_t i = 0; i < config.hidden.size(); ++i) {
    layers_.emplace_back(store, prefix + "/h" + std::to_string(i), in, config.hidden[i]);
    in = config.hidden[i];
  }
  layers_.emplace_back(store, prefix + "/out", in, config.output);
}

Tensor Mlp::Forward(Graph& g, Tensor x) const {
  SSC_CHECK_EQ(x.shape().last(), config_.input);
  for (size_t i = 0; i + 1 < layers_.size(); ++i) x = Activate(layers_[i].Forward(g, x), config_.act);
  return layers_.back().Forward(g, x);
}

std::vector<int> Mlp::ParamIndices() const {
  std::vector<int> out;
  for (const Dense& d : layers_) {
    out.push_back(d.w_index());
    out.push_back(d.b_index());
  }
  return out;
}

Highway::Highway(ParamStore& store, const std::string& prefix, int input, int hidden, int layers, int output,
                 Init out_w_init, Init out_b_init)
    : hidden_(hidden) {
  in_ = Dense(store, prefix + "/in", input, hidden);
  for (int i = 0; i < layers; ++i) gates_.emplace_back(store, prefix + "/hw" + std::to_string(i), hidden, 2 * hidden);
  out_ = Dense(store, prefix + "/out", hidden, output, out_w_init, out_b_init);
}

Tensor Highway::Forward(Graph& g, Tensor x) const {
  x = in_.Forward(g, x);
  for (const Dense& layer : gates_) {
    const Tensor ab = layer.Forward(g, x);
    const Tensor a = nn::Tanh(nn::Slice(ab, -1, 0, hidden_));
    const Tensor gate = nn::Sigmoid(nn::Slice(ab, -1, hidden_, hidden_));
    x = x + (a - x) * gate;
  }
  return out_.Forward(g, x);
}

namespace {
int Pooled(int n) { return (n - 1) / 2 + 1; }
}  // namespace

ResNetTorso::ResNetTorso(ParamStore& store, const std::string& prefix, const ResNetConfig& config)
    : config_(config), store_(&store) {
  SSC_CHECK_MSG(!config.channels.empty(), "ResNet needs at least one section");
  SSC_CHECK_GE(config.blocks, 0);
  int c = config.in_channels, h = config.height, w = config.width;
  for (size_t s = 0; s < config.channels.size(); ++s) {
    const int out = config.channels[s];
    const std::string p = prefix + "/s" + std::to_string(s);
    Section sec;
    sec.conv_w = store.Add(p + "/conv/w", {9 * c, out});
    sec.conv_b = store.Add(p + "/conv/b", {out}, Init::Zeros());
    for (int b = 0; b < config.blocks; ++b) {
      for (int k = 0; k < 2; ++k) {
        const std::string q = p + "/res" + std::to_string(b) + "/conv" + std::to_string(k);
        sec.res.push_back(store.Add(q + "/w", {9 * out, out}));
        sec.res.push_back(store.Add(q + "/b", {out}, Init::Zeros()));
      }
    }
    sections_.push_back(std::move(sec));
    c = out;
    h = Pooled(h);
    w = Pooled(w);
  }
  flat_ = c * h * w;
  linear_ = Dense(store, prefix + "/torso", flat_, config.torso);
}

Tensor ResNetTorso::Forward(Graph& g, Tensor x) const {
  SSC_CHECK_MSG(x.shape().rank() == 4 && x.dim(1) == config_.height && x.dim(2) == config_.width &&
                    x.dim(3) == config_.in_channels,
                "ResNet input " + x.shape().ToString() + " does not match the configured " +
                    std::to_string(config_.height) + "x" + std::to_string(config_.width) + "x" +
                    std::to_string(config_.in_channels));
  ParamStore& st = *store_;
  for (const Section& sec : sections_) {
    x = nn::MaxPool3x3s2(nn::Conv2d3x3(x, g.Param(st, sec.conv_w), g.Param(st, sec.conv_b)));
    for (size_t r = 0; r < sec.res.size(); r += 4) {
      // relu -> conv fused (nn::ReluConv2d3x3): no relu output or its gradient is stored.
      Tensor y = nn::ReluConv2d3x3(x, g.Param(st, sec.res[r]), g.Param(st, sec.res[r + 1]));
      y = nn::ReluConv2d3x3(y, g.Param(st, sec.res[r + 2]), g.Param(st, sec.res[r + 3]));
      x = x + y;
    }
  }
  x = nn::Reshape(nn::Relu(x), {x.dim(0), flat_});
  return nn::Relu(linear_.Forward(g, x));
}

double ResNetTorso::ForwardFlopsPerFrame() const {
  double flops = 0;
  int c = config_.in_channels, h = config_.height, w = config_.width;
  for (int out : config_.channels) {
    flops += 2.0 * h * w * 9 * c * out;
    h = Pooled(h);
    w = Pooled(w);
    flops += config_.blocks * 2 * (2.0 * h * w * 9 * out * out);
    c = out;
  }
  return flops + 2.0 * flat_ * config_.torso;
}

Tensor ImageInput(Graph& g, std::span<const uint8_t> pixels, int64_t n, int h, int w, int c) {
  const int64_t size = n * h * w * c;
  SSC_CHECK_MSG(static_cast<int64_t>(pixels.size()) == size,
                "image input has " + std::to_string(pixels.size()) + " bytes, expected " + std::to_string(size));
  Tensor x = g.Input({n, h, w, c});
  float* out = x.data();
  constexpr float kInv255 = 1.f / 255.f;
  for (int64_t i = 0; i < size; ++i) out[i] = static_cast<float>(pixels[static_cast<size_t>(i)]) * kInv255;
  return x;
}

namespace {
// Maximal runs of consecutive column indices: (start, length).
std::vector<std::pair<int, int>> Runs(std::span<const int> cols) {
  std::vector<std::pair<int, int>> runs;
  for (size_t i = 0; i < cols.size(); ++i) {
    if (!runs.empty() && runs.back().first + runs.back().second == cols[i])
      ++runs.back().second;
    else
      runs.emplace_back(cols[i], 1);
  }
  return runs;
}
}  // namespace

Tensor SelectColumns(Tensor x, std::span<const int> columns) {
  SSC_CHECK(!columns.empty());
  const auto runs = Runs(columns);
  if (runs.size() == 1) {
    if (runs[0].first == 0 && runs[0].second == x.shape().last()) return x;
    return nn::Slice(x, -1, runs[0].first, runs[0].second);
  }
  std::vector<Tensor> parts;
  for (const auto& [start, len] : runs) parts.push_back(nn::Slice(x, -1, start, len));
  return nn::Concat(parts, -1);
}

Tensor MergeColumns(Tensor a, std::span<const int> a_cols, Tensor b, std::span<const int> b_cols) {
  const int total = static_cast<int>(a_cols.size() + b_cols.size());
  SSC_CHECK_EQ(a.shape().last(), static_cast<int64_t>(a_cols.size()));
  SSC_CHECK_EQ(b.shape().last(), static_cast<int64_t>(b_cols.size()));
  // owner[c] = (which tensor, column inside it).
  std::vector<std::pair<int, int>> owner(static_cast<size_t>(total), {-1, -1});
  for (size_t i = 0; i < a_cols.size(); ++i) owner[static_cast<size_t>(a_cols[i])] = {0, static_cast<int>(i)};
  for (size_t i = 0; i < b_cols.size(); ++i) owner[static_cast<size_t>(b_cols[i])] = {1, static_cast<int>(i)};
  std::vector<Tensor> parts;
  for (int c = 0; c < total;) {
    const auto [src, start] = owner[static_cast<size_t>(c)];
    SSC_CHECK_MSG(src >= 0, "merge columns do not partition the output");
    int len = 1;
    while (c + len < total && owner[static_cast<size_t>(c + len)].first == src &&
           owner[static_cast<size_t>(c + len)].second == start + len)
      ++len;
    const Tensor t = src == 0 ? a : b;
    parts.push_back(len == t.shape().last() ? t : nn::Slice(t, -1, start, len));
    c += len;
  }
  return parts.size() == 1 ? parts[0] : nn::Concat(parts, -1);
}

}  // namespace ssc::models
