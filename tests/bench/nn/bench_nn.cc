// Benchmark of the paper's solver net on ssc::nn (the figures tests/bench/nn/run.sh compares
// with PyTorch in the same run): the training step (unroll forward over (T+1) x B frames,
// backward, RMSProp) at T=20, B=16 on 72x96 and 22x22 observations, batch-16 inference
// (SolverNet::Step), for 1 and 2 threads; where a training step's time goes (CNN forward,
// the rest of the forward, backward, optimizer; the CNN torso's forward(+backward) and the
// LSTM core + heads' forward+backward measured alone); the
// achieved GFLOP/s (convolution + linear + LSTM FLOPs) against a 1024^3 SGEMM of the same
// kernel path measured here. Prints one JSON line, with the kernel path that ran ("kernels":
// avx512, avx2 or plain; SSC_KERNELS=avx2 runs the AVX2 path on an AVX-512 machine). Shapes
// must match torch_solver.py's SHAPES; "location" (not a default) is the small net of
// deploy/experiments/location/oracle.yaml on its 16x16 RGB observations.
//
//   bench_nn [--threads 1,2] [--shapes 72x96,22x22[,location]] [--min_seconds 2] [--unroll 20] [--batch 16]
//            [--steps N]
//
// --steps N: a fixed amount of work instead (for perf stat on a shared machine, whose
// cycle counts are steadier than its wall time): one warm-up and then exactly N training
// steps per shape and thread count, nothing else; prints the mean step time.
#include "common/nn/eigen.h"  // first: Eigen with GCC 12's AVX-512 false positive silenced

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/base/json.h"
#include "common/base/rng.h"
#include "common/models/solver_net.h"
#include "common/nn/kernels.h"
#include "common/nn/nn.h"

namespace ssc::models {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// One warm-up call, then at least `min_calls` calls and `min_seconds`; returns the fastest
// call (the 2 cores are shared, so the minimum is the stable figure). Same rule as
// torch_solver.py.
template <typename F>
double BestSeconds(F&& fn, int min_calls, double min_seconds) {
  fn();
  double best = 1e30, total = 0;
  int calls = 0;
  do {
    const auto t0 = Clock::now();
    fn();
    const double dt = Seconds(t0, Clock::now());
    best = std::min(best, dt);
    total += dt;
    ++calls;
  } while (calls < min_calls || total < min_seconds);
  return best;
}

struct ShapeSpec {
  int h, w, c, actions, goal_dim;
  bool location_net = false;  // the location experiments' small net, not the paper's
};
const std::map<std::string, ShapeSpec>& Shapes() {
  static const std::map<std::string, ShapeSpec> kShapes = {
      {"72x96", {72, 96, 3, 45, 6}}, {"22x22", {22, 22, 3, 4, 4}}, {"location", {16, 16, 3, 4, 2, true}}};
  return kShapes;
}

// The solver of deploy/experiments/location/oracle.yaml (its solver: section).
SolverNetConfig NetConfig(const ShapeSpec& sp) {
  SolverNetConfig c = SolverNetConfig::Paper(sp.h, sp.w, sp.c, sp.actions, sp.goal_dim);
  if (sp.location_net) {
    c.channels = {8, 16};
    c.blocks = 1;
    c.torso = 64;
    c.goal_embed = 32;
    c.lstm = 64;
    c.policy_hidden = 32;
    c.value_hidden = 32;
  }
  return c;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// The peak: the active kernel path's SGEMM (the one the nets' linear layers and LSTM use).
double GemmGflops(double min_seconds) {
  const int n = 1024;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  const nn::kernels::Table& k = nn::kernels::Active();
  const double sec =
      BestSeconds([&] { k.gemm(false, false, n, n, n, a.data(), n, b.data(), n, false, c.data(), n); }, 3, min_seconds);
  return 2.0 * n * n * n / sec / 1e9;
}

struct Args {
  std::vector<int> threads = {1, 2};
  std::vector<std::string> shapes = {"72x96", "22x22"};
  double min_seconds = 2.0;
  int unroll = 20, batch = 16;
  int steps = 0;  // > 0: only N training steps per shape (see the top)
};

int Main(int argc, char** argv) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) {
      std::fprintf(stderr, "bench_nn: flag %s needs a value\n", flag.c_str());
      return 2;
    }
    const std::string value = argv[++i];
    if (flag == "--threads") {
      args.threads.clear();
      for (const std::string& t : Split(value)) args.threads.push_back(std::atoi(t.c_str()));
    } else if (flag == "--shapes") {
      args.shapes = Split(value);
    } else if (flag == "--min_seconds") {
      args.min_seconds = std::atof(value.c_str());
    } else if (flag == "--unroll") {
      args.unroll = std::atoi(value.c_str());
    } else if (flag == "--batch") {
      args.batch = std::atoi(value.c_str());
    } else if (flag == "--steps") {
      args.steps = std::atoi(value.c_str());
    } else {
      std::fprintf(stderr, "bench_nn: unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  for (const std::string& s : args.shapes)
    if (!Shapes().count(s)) {
      std::fprintf(stderr, "bench_nn: unknown shape %s (known: 72x96, 22x22, location)\n", s.c_str());
      return 2;
    }
  for (int t : args.threads)
    if (t < 1) {
      std::fprintf(stderr, "bench_nn: --threads entries must be >= 1\n");
      return 2;
    }

  const int T = args.unroll, B = args.batch, T1 = T + 1;
  JsonObject out;
  out.Add("bench", "bench_nn").Add("kernels", nn::kernels::IsaName(nn::kernels::Active().isa));
  out.Add("unroll", T).Add("batch", B);
  for (int threads : args.threads) {
    nn::SetNumThreads(threads);
    const std::string ts = "_t" + std::to_string(threads);
    if (args.steps == 0) out.Add("gemm1024" + ts + "_gflops", GemmGflops(args.min_seconds / 2));
    for (const std::string& name : args.shapes) {
      const ShapeSpec& sp = Shapes().at(name);
      const SolverNetConfig config = NetConfig(sp);
      nn::ParamStore store;
      SolverNet net(config, store);
      store.Initialize(1);
      nn::RmsProp opt(store, {/*learning_rate=*/2e-4f, /*decay=*/0.99f, /*epsilon=*/0.01f});
      Rng rng(7);
      std::vector<uint8_t> obs(static_cast<size_t>(T1 * B * net.frame_size()));
      for (uint8_t& p : obs) p = static_cast<uint8_t>(rng.UniformInt(256));
      std::vector<float> goals(static_cast<size_t>(T1 * B * sp.goal_dim));
      for (float& v : goals) v = rng.UniformF();
      std::vector<uint8_t> starts(static_cast<size_t>(T1 * B));
      for (uint8_t& s : starts) s = rng.Uniform() < 0.05 ? 1 : 0;
      const std::vector<float> state(static_cast<size_t>(B * net.state_size()), 0.f);
      std::vector<float> loss_w(static_cast<size_t>(T1 * B * sp.actions));
      for (float& v : loss_w) v = static_cast<float>(rng.Normal());

      // Training step; the breakdown is taken from the fastest step.
      nn::Graph g;
      double fwd = 0, bwd = 0, optim = 0;
      auto train = [&] {
        const auto t0 = Clock::now();
        g.Reset();
        const auto u = net.Unroll(g, T1, B, obs, goals, starts, state);
        // A stand-in for the V-trace loss with the same graph shape (both heads used).
        const nn::Tensor loss = nn::Sum(u.logits * g.Constant(u.logits.shape(), loss_w)) +
                                nn::Sum(nn::Square(u.values)) * 0.5f;
        const auto t1 = Clock::now();
        store.ZeroGrad();
        g.Backward(loss);
        const auto t2 = Clock::now();
        opt.Step(store);
        const auto t3 = Clock::now();
        if (fwd == 0 || Seconds(t0, t3) < fwd + bwd + optim) {
          fwd = Seconds(t0, t1);
          bwd = Seconds(t1, t2);
          optim = Seconds(t2, t3);
        }
      };
      const std::string key = name + ts;
      if (args.steps > 0) {
        train();
        const auto t0 = Clock::now();
        for (int i = 0; i < args.steps; ++i) train();
        out.Add("steps_" + key, args.steps).Add("steps_" + key + "_mean_ms", 1e3 * Seconds(t0, Clock::now()) / args.steps);
        continue;
      }
      const double train_sec = BestSeconds(train, 3, args.min_seconds);
      if (threads == args.threads.front()) out.Add("forward_mflop_per_frame_" + name, net.ForwardFlopsPerFrame() / 1e6);
      out.Add("train_" + key + "_fps", T * B / train_sec);
      // The CNN alone (forward, and forward + backward) over the same (T+1)*B frames.
      nn::Graph cg;
      double cnn_fwd = 1e30;
      auto cnn = [&](bool backward) {
        const auto t0 = Clock::now();
        cg.Reset();
        const nn::Tensor x = ImageInput(cg, obs, int64_t{T1} * B, sp.h, sp.w, sp.c);
        const nn::Tensor loss = nn::Sum(net.torso().Forward(cg, x));
        cnn_fwd = std::min(cnn_fwd, Seconds(t0, Clock::now()));
        if (backward) {
          store.ZeroGrad();
          cg.Backward(loss);
        }
      };
      const double cnn_fwd_bwd = BestSeconds([&] { cnn(true); }, 2, args.min_seconds / 2);
      // The LSTM core and heads alone (forward + backward) from given features.
      std::vector<float> feats(static_cast<size_t>(T1 * B * net.feature_size()));
      for (float& v : feats) v = rng.UniformF();
      nn::Graph rg;
      const double core_fwd_bwd = BestSeconds(
          [&] {
            rg.Reset();
            const nn::Tensor f = rg.Variable({int64_t{T1} * B, net.feature_size()}, feats);
            const auto u = net.UnrollFromFeatures(rg, T1, B, f, starts, state);
            const nn::Tensor loss = nn::Sum(u.logits * rg.Constant(u.logits.shape(), loss_w)) +
                                    nn::Sum(nn::Square(u.values)) * 0.5f;
            store.ZeroGrad();
            rg.Backward(loss);
          },
          3, args.min_seconds / 4);
      out.Add("train_" + key + "_ms", JsonObject()
                                          .Add("step", 1e3 * train_sec)
                                          .Add("forward", 1e3 * fwd)
                                          .Add("backward", 1e3 * bwd)
                                          .Add("rmsprop", 1e3 * optim)
                                          .Add("cnn_forward", 1e3 * cnn_fwd)
                                          .Add("cnn_forward_backward", 1e3 * cnn_fwd_bwd)
                                          .Add("lstm_heads_forward_backward", 1e3 * core_fwd_bwd));
      // Training FLOPs: forward, plus input and weight gradients (~2x forward).
      const double train_flops = 3.0 * net.ForwardFlopsPerFrame() * T1 * B;
      out.Add("train_" + key + "_gflops", train_flops / train_sec / 1e9);

      // Batch-B inference step (the actor's path).
      std::vector<float> istate(static_cast<size_t>(B * net.state_size()), 0.f);
      std::vector<float> logits(static_cast<size_t>(B * sp.actions)), value(static_cast<size_t>(B));
      const std::span<const uint8_t> iobs(obs.data(), static_cast<size_t>(B * net.frame_size()));
      const std::span<const float> igoal(goals.data(), static_cast<size_t>(B * sp.goal_dim));
      const std::span<const uint8_t> istart(starts.data(), static_cast<size_t>(B));
      const double infer_sec = BestSeconds([&] { net.Step(B, iobs, igoal, istate, istart, logits, value, istate); },
                                           20, args.min_seconds / 2);
      out.Add("infer_" + key + "_fps", B / infer_sec);
      nn::Graph ig;
      const double infer_cnn_sec = BestSeconds(
          [&] {
            ig.Reset();
            nn::NoGradGuard no_grad(ig);
            net.torso().Forward(ig, ImageInput(ig, iobs, B, sp.h, sp.w, sp.c));
          },
          20, args.min_seconds / 4);
      out.Add("infer_" + key + "_ms", JsonObject().Add("step", 1e3 * infer_sec).Add("cnn_forward", 1e3 * infer_cnn_sec));
      out.Add("infer_" + key + "_gflops", net.ForwardFlopsPerFrame() * B / infer_sec / 1e9);
    }
  }
  std::printf("%s\n", out.Str().c_str());
  return 0;
}

}  // namespace
}  // namespace ssc::models

int main(int argc, char** argv) { return ssc::models::Main(argc, argv); }
