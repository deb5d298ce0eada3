// Micro-benchmark of ssc::nn's convolutional hot path: Conv2d3x3 forward/backward GFLOP/s on
// the solver's layer shapes, and frames/s of the solver's ResNet torso (3 sections of
// 16/32/32 channels: conv3x3 + maxpool 3x3/2 + 2 residual blocks) for batch-16 inference and
// a T=20 x B=16 forward+backward. Prints one JSON line, with the kernel path that ran
// ("kernels"; SSC_KERNELS chooses another: common/nn/kernels.h).
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "common/base/rng.h"
#include "common/nn/kernels.h"
#include "common/nn/nn.h"

namespace ssc::nn {
namespace {

using Clock = std::chrono::steady_clock;

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// Runs fn after one warm-up at least 3 times and for at least min_seconds; returns the
// fastest call's seconds (the 2 cores are shared, so the minimum is the stable figure).
template <typename F>
double TimePerCall(F&& fn, double min_seconds = 1.0) {
  fn();
  int calls = 0;
  double best = 1e30, total = 0.0;
  do {
    const auto t0 = Clock::now();
    fn();
    const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
    best = std::min(best, dt);
    total += dt;
    ++calls;
  } while (calls < 3 || total < min_seconds);
  return best;
}

struct Torso {
  struct Section {
    int conv_w, conv_b;
    int res_w[4], res_b[4];
  };
  Torso(ParamStore& s, int64_t in_channels) {
    const int64_t channels[3] = {16, 32, 32};
    int64_t cin = in_channels;
    for (int i = 0; i < 3; ++i) {
      Section sec{};
      std::string p = "s";
      p += std::to_string(i);  // not "s" + to_string(i): a GCC 12 -Wrestrict false positive
      sec.conv_w = s.Add(p + "/conv/w", {9 * cin, channels[i]});
      sec.conv_b = s.Add(p + "/conv/b", {channels[i]}, Init::Zeros());
      for (int j = 0; j < 4; ++j) {
        sec.res_w[j] = s.Add(p + "/res" + std::to_string(j) + "/w", {9 * channels[i], channels[i]});
        sec.res_b[j] = s.Add(p + "/res" + std::to_string(j) + "/b", {channels[i]}, Init::Zeros());
      }
      sections.push_back(sec);
      cin = channels[i];
    }
  }
  Tensor Forward(Graph& g, ParamStore& s, Tensor x) const {
    for (const Section& sec : sections) {
      x = MaxPool3x3s2(Conv2d3x3(x, g.Param(s, sec.conv_w), g.Param(s, sec.conv_b)));
      for (int blk = 0; blk < 2; ++blk) {
        Tensor h = ReluConv2d3x3(x, g.Param(s, sec.res_w[2 * blk]), g.Param(s, sec.res_b[2 * blk]));
        h = ReluConv2d3x3(h, g.Param(s, sec.res_w[2 * blk + 1]), g.Param(s, sec.res_b[2 * blk + 1]));
        x = x + h;
      }
    }
    return Relu(x);
  }
  std::vector<Section> sections;
};

double ConvFlops(int64_t n, int64_t h, int64_t w, int64_t c, int64_t co) { return 2.0 * n * h * w * 9 * c * co; }

// Multiply-add FLOPs of one torso forward per frame.
double TorsoFlopsPerFrame(int64_t h, int64_t w) {
  const int64_t channels[3] = {16, 32, 32};
  int64_t cin = 3;
  double f = 0;
  for (int64_t co : channels) {
    f += ConvFlops(1, h, w, cin, co);
    h = (h - 1) / 2 + 1;
    w = (w - 1) / 2 + 1;
    f += 4 * ConvFlops(1, h, w, co, co);
    cin = co;
  }
  return f;
}

std::string ConvLayer(const char* name, int64_t n, int64_t h, int64_t w, int64_t c, int64_t co) {
  ParamStore s;
  const int wi = s.Add("w", {9 * c, co});
  const int bi = s.Add("b", {co}, Init::Zeros());
  s.Initialize(1);
  Rng rng(2);
  std::vector<float> x(static_cast<size_t>(n * h * w * c));
  for (float& v : x) v = rng.UniformF();
  Graph g;
  const double fwd = TimePerCall([&] {
    g.Reset();
    NoGradGuard ng(g);
    Conv2d3x3(g.Constant({n, h, w, c}, x), g.Param(s, wi), g.Param(s, bi));
  }, 0.5);
  // Forward + backward (input gradient and weight gradient); backward = total - forward.
  const double both = TimePerCall([&] {
    g.Reset();
    // As in the torso: the RGB input needs no gradient, every later one does.
    Tensor in = c >= 16 ? g.Variable({n, h, w, c}, x) : g.Constant({n, h, w, c}, x);
    Tensor y = Conv2d3x3(in, g.Param(s, wi), g.Param(s, bi));
    g.Backward(Sum(y));
  }, 0.5);
  const double flops = ConvFlops(n, h, w, c, co);
  char buf[256];
  std::snprintf(buf, sizeof(buf), "\"%s\":{\"fwd_gflops\":%.1f,\"bwd_gflops\":%.1f}", name, flops / fwd * 1e-9,
                2 * flops / (both - fwd) * 1e-9);
  return buf;
}

std::string TorsoFigures(const std::string& name, int64_t h, int64_t w) {
  ParamStore s;
  Torso torso(s, 3);
  s.Initialize(3);
  Rng rng(4);
  const int64_t infer_batch = 16, train_batch = 20 * 16;
  std::vector<float> x(static_cast<size_t>(train_batch * h * w * 3));
  for (float& v : x) v = rng.UniformF();
  Graph g;
  const double infer = TimePerCall([&] {
    g.Reset();
    NoGradGuard ng(g);
    torso.Forward(g, s, g.Constant({infer_batch, h, w, 3}, std::span<const float>(x).first(infer_batch * h * w * 3)));
  }, std::getenv("SSC_BENCH_INFER_ONLY") != nullptr ? 5.0 : 1.0);
  if (std::getenv("SSC_BENCH_INFER_ONLY") != nullptr) {  // profiling aid
    char buf[96];
    std::snprintf(buf, sizeof(buf), "\"torso_%s\":{\"infer_b16_fps\":%.0f}", name.c_str(), infer_batch / infer);
    return buf;
  }
  auto train_step = [&] {
    g.Reset();
    s.ZeroGrad();
    Tensor y = torso.Forward(g, s, g.Constant({train_batch, h, w, 3}, x));
    g.Backward(Mean(y));
  };
  const double train = TimePerCall(train_step, 2.0);
  // Page faults of one more step: ~0 when the arena reuses its buffers.
  const long faults0 = MinorFaults();
  train_step();
  const long faults = MinorFaults() - faults0;
  const double flops = TorsoFlopsPerFrame(h, w);
  char buf[320];
  std::snprintf(buf, sizeof(buf),
                "\"torso_%s\":{\"infer_b16_fps\":%.0f,\"infer_gflops\":%.1f,\"train_t20b16_fps\":%.0f,"
                "\"train_gflops\":%.1f,\"train_step_page_faults\":%ld,\"train_arena_mb\":%.0f}",
                name.c_str(), infer_batch / infer, infer_batch * flops / infer * 1e-9, train_batch / train,
                3 * train_batch * flops / train * 1e-9, faults, static_cast<double>(g.arena().allocated_bytes()) / (1 << 20));
  return buf;
}

}  // namespace
}  // namespace ssc::nn

// Optional argument: "layers" or "torso" runs only that part (for profiling).
int main(int argc, char** argv) {
  using namespace ssc::nn;
  SetNumThreads(1);
  const std::string only = argc > 1 ? argv[1] : "";
  // Layers run on one thread; the torso on one and on two.
  std::string out = "{\"bench\":\"nn_conv\",\"kernels\":\"" + std::string(kernels::IsaName(kernels::Active().isa)) +
                    "\",\"layer_threads\":1";
  if (only != "torso") {
  out += "," + ConvLayer("conv_72x96_3to16_b16", 16, 72, 96, 3, 16);
  out += "," + ConvLayer("conv_36x48_16to16_b16", 16, 36, 48, 16, 16);
  out += "," + ConvLayer("conv_36x48_16to32_b16", 16, 36, 48, 16, 32);
  out += "," + ConvLayer("conv_18x24_32to32_b16", 16, 18, 24, 32, 32);
  out += "," + ConvLayer("conv_9x12_32to32_b16", 16, 9, 12, 32, 32);
  }
  if (only != "layers") {
  for (int threads : {1, 2}) {
    SetNumThreads(threads);
    const std::string suffix = threads == 1 ? "" : "_2threads";
    out += "," + TorsoFigures("72x96" + suffix, 72, 96);
    out += "," + TorsoFigures("22x22" + suffix, 22, 22);
  }
  SetNumThreads(1);
  }
  out += "}";
  std::puts(out.c_str());
  return 0;
}
