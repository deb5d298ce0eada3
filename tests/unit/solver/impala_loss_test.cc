// The IMPALA loss: its gradients against central finite differences (targets held fixed, as
// the learner treats them), its terms against a direct computation, and batch stacking.
#include "solver_learner/impala_loss.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "common/base/rng.h"
#include "solver_learner/batch.h"

namespace ssc::solver {
namespace {

constexpr int kT = 3, kB = 2, kA = 3, kD = 4;

// A tiny batch with an episode end in column 1 and rewards, random behaviour logits.
TrajectoryBatch TinyBatch(Rng& rng) {
  const TrajectoryShape shape{.unroll_length = kT, .height = 1, .width = 1, .channels = 1, .num_actions = kA,
                              .goal_dim = 1};
  TrajectoryBatch batch(BatchShape{shape, kB});
  for (int t = 0; t < kT; ++t) {
    for (int b = 0; b < kB; ++b) {
      const size_t row = static_cast<size_t>(t) * kB + b;
      batch.actions[row] = static_cast<int32_t>(rng.UniformInt(kA));
      batch.rewards[row] = (t == 1 && b == 1) ? 1.0f : 0.0f;
      batch.discounts[row] = (t == 1 && b == 1) ? 0.0f : 1.0f;
      for (int a = 0; a < kA; ++a) batch.behaviour_logits[row * kA + a] = static_cast<float>(rng.Uniform(-1, 1));
    }
  }
  return batch;
}

// logits = x W + c, values = x v + d over features x [(T+1)*B, D].
struct TinyNet {
  std::vector<float> x, w, c, v, d;
  explicit TinyNet(Rng& rng) {
    auto fill = [&](std::vector<float>& p, size_t n, double scale) {
      p.resize(n);
      for (float& e : p) e = static_cast<float>(rng.Uniform(-scale, scale));
    };
    fill(x, (kT + 1) * kB * kD, 1.0);
    fill(w, kD * kA, 0.7);
    fill(c, kA, 0.3);
    fill(v, kD, 0.7);
    fill(d, 1, 0.3);
  }
  std::vector<float>* param(int i) { return i == 0 ? &w : i == 1 ? &c : i == 2 ? &v : &d; }
};

struct Built {
  nn::Tensor w, c, v, d, logits, values;
};

Built Forward(nn::Graph& g, TinyNet& net) {
  Built b;
  nn::Tensor x = g.Constant({(kT + 1) * kB, kD}, net.x);
  b.w = g.Variable({kD, kA}, net.w);
  b.c = g.Variable({kA}, net.c);
  b.v = g.Variable({kD, 1}, net.v);
  b.d = g.Variable({1}, net.d);
  b.logits = nn::Reshape(nn::Linear(x, b.w, b.c), {kT + 1, kB, kA});
  b.values = nn::Reshape(nn::Linear(x, b.v, b.d), {kT + 1, kB});
  return b;
}

ImpalaLossOptions Options() {
  ImpalaLossOptions o;
  o.discount = 0.9f;
  o.baseline_cost = 0.5f;
  o.entropy_cost = 0.05f;
  return o;
}

TEST(ImpalaLossTest, GradientsMatchFiniteDifferences) {
  Rng rng(5);
  TrajectoryBatch batch = TinyBatch(rng);
  TinyNet net(rng);
  const ImpalaLossOptions opt = Options();

  nn::Graph g;
  Built b = Forward(g, net);
  const ImpalaTargets targets = ComputeImpalaTargets(b.logits, b.values, batch, opt);
  ImpalaLoss loss = BuildImpalaLoss(b.logits, b.values, batch, targets, opt);
  g.Backward(loss.total);
  std::vector<std::vector<float>> analytic;
  for (nn::Tensor p : {b.w, b.c, b.v, b.d}) analytic.emplace_back(p.grad(), p.grad() + p.size());

  // Central differences of the loss with the V-trace targets held fixed.
  auto loss_at = [&]() {
    nn::Graph h;
    Built bb = Forward(h, net);
    return static_cast<double>(BuildImpalaLoss(bb.logits, bb.values, batch, targets, opt).total.item());
  };
  const float eps = 1e-2f;
  int checked = 0;
  for (int i = 0; i < 4; ++i) {
    std::vector<float>& p = *net.param(i);
    for (size_t j = 0; j < p.size(); ++j) {
      const float saved = p[j];
      p[j] = saved + eps;
      const double up = loss_at();
      p[j] = saved - eps;
      const double down = loss_at();
      p[j] = saved;
      const double numeric = (up - down) / (2.0 * eps);
      EXPECT_NEAR(analytic[static_cast<size_t>(i)][j], numeric, 2e-3 + 2e-2 * std::abs(numeric))
          << "param " << i << " element " << j;
      ++checked;
    }
  }
  EXPECT_EQ(checked, kD * kA + kA + kD + 1);
}

TEST(ImpalaLossTest, TermsMatchDirectComputation) {
  Rng rng(9);
  TrajectoryBatch batch = TinyBatch(rng);
  TinyNet net(rng);
  const ImpalaLossOptions opt = Options();
  nn::Graph g;
  Built b = Forward(g, net);
  const ImpalaTargets tg = ComputeImpalaTargets(b.logits, b.values, batch, opt);
  const ImpalaLoss loss = BuildImpalaLoss(b.logits, b.values, batch, tg, opt);

  double pg = 0, baseline = 0, neg_entropy = 0;
  const float* lg = b.logits.data();
  const float* vals = b.values.data();
  for (int t = 0; t < kT; ++t) {
    for (int bb = 0; bb < kB; ++bb) {
      const size_t row = static_cast<size_t>(t) * kB + bb;
      double mx = -1e30, z = 0;
      for (int a = 0; a < kA; ++a) mx = std::max<double>(mx, lg[row * kA + a]);
      for (int a = 0; a < kA; ++a) z += std::exp(lg[row * kA + a] - mx);
      for (int a = 0; a < kA; ++a) {
        const double logp = lg[row * kA + a] - mx - std::log(z);
        neg_entropy += std::exp(logp) * logp;
        if (a == batch.actions[row]) pg -= logp * tg.pg_advantages(t, bb);
      }
      baseline += 0.5 * opt.baseline_cost * std::pow(tg.vs(t, bb) - vals[row], 2);
    }
  }
  EXPECT_NEAR(loss.policy_loss, pg, 1e-4);
  EXPECT_NEAR(loss.baseline_loss, baseline, 1e-4);
  EXPECT_NEAR(loss.entropy_loss, opt.entropy_cost * neg_entropy, 1e-5);
  EXPECT_NEAR(loss.total.item(), pg + baseline + opt.entropy_cost * neg_entropy, 1e-4);
  // The episode end (discount 0 at t=1, column 1): v_1 = V + rho (r - V), no bootstrap.
  const double rho = std::min(1.0, std::exp(static_cast<double>(tg.log_rhos(1, 1))));
  EXPECT_NEAR(tg.vs(1, 1), vals[1 * kB + 1] + rho * (1.0 - vals[1 * kB + 1]), 1e-5);
}

TEST(ImpalaLossTest, OnPolicyLogRhosAreZero) {
  Rng rng(2);
  TrajectoryBatch batch = TinyBatch(rng);
  TinyNet net(rng);
  nn::Graph g;
  Built b = Forward(g, net);
  // Behaviour logits equal to the learner's (shifted by a constant: same policy).
  for (int r = 0; r < kT * kB; ++r)
    for (int a = 0; a < kA; ++a) batch.behaviour_logits[r * kA + a] = b.logits.data()[r * kA + a] + 2.5f;
  const ImpalaTargets tg = ComputeImpalaTargets(b.logits, b.values, batch, Options());
  EXPECT_LT(tg.log_rhos.abs().maxCoeff(), 1e-5f);
}

// Column 0: an episode cut by its step limit at t=1 (reward 0); column 1: a success at t=1
// (reward 1). Both start a new episode at observation 2. All logits 0 and equal to the
// behaviour's: on-policy, rho = c = 1, so v_t = r_t + gamma v_{t+1} within an episode.
struct EpisodeEnds {
  static constexpr int kT = 3, kB = 2, kA = 2;
  static constexpr float kGamma = 0.9f;
  TrajectoryBatch batch{BatchShape{TrajectoryShape{.unroll_length = kT, .height = 1, .width = 1, .channels = 1,
                                                   .num_actions = kA, .goal_dim = 1},
                                   kB}};
  // V(x_t) of rows t*B + b, t = 0..T (row T*B + b bootstraps column b).
  std::vector<float> values = {0.3f, 0.2f, 0.5f, 0.4f, 0.8f, 0.7f, 0.6f, 0.1f};
  std::vector<float> logits = std::vector<float>((kT + 1) * kB * kA, 0.0f);
  EpisodeEnds() {
    for (int t = 0; t < kT; ++t) {
      for (int b = 0; b < kB; ++b) batch.discounts[static_cast<size_t>(t * kB + b)] = t == 1 ? 0.0f : 1.0f;
    }
    for (int b = 0; b < kB; ++b) batch.episode_start[static_cast<size_t>(2 * kB + b)] = 1;
    batch.rewards[1 * kB + 1] = 1.0f;
    batch.truncated[1 * kB + 0] = 1;
  }
  ImpalaTargets Targets(bool bootstrap_time_limit) const {
    nn::Graph g;
    ImpalaLossOptions o;
    o.discount = kGamma;
    o.bootstrap_time_limit = bootstrap_time_limit;
    return ComputeImpalaTargets(g.Constant({(kT + 1) * kB, kA}, logits), g.Constant({(kT + 1) * kB, 1}, values),
                                batch, o);
  }
};

TEST(ImpalaLossTest, TimeLimitCutBootstrapsFromTheLastValueWhereASuccessEndsAtItsReward) {
  EpisodeEnds e;
  const ImpalaTargets on = e.Targets(/*bootstrap_time_limit=*/true);
  const ImpalaTargets off = e.Targets(/*bootstrap_time_limit=*/false);
  // The cut step: gamma * V(x_1) = 0.9 * 0.5 instead of the terminal target r = 0.
  EXPECT_NEAR(on.vs(1, 0), 0.45f, 1e-6);
  EXPECT_NEAR(off.vs(1, 0), 0.0f, 1e-6);
  EXPECT_NEAR(on.vs(1, 0) - off.vs(1, 0), EpisodeEnds::kGamma * e.values[1 * 2 + 0], 1e-6);
  // ...and the step before it sees the bootstrap through the trace: 0 + 0.9 * 0.45.
  EXPECT_NEAR(on.vs(0, 0), 0.405f, 1e-6);
  EXPECT_NEAR(off.vs(0, 0), 0.0f, 1e-6);
  // A_1 = gamma V(x_1) - V(x_1) = -0.05 (terminal: -0.5).
  EXPECT_NEAR(on.pg_advantages(1, 0), -0.05f, 1e-6);
  EXPECT_NEAR(off.pg_advantages(1, 0), -0.5f, 1e-6);
  // The success still ends at its reward, with or without the bootstrap: v_1 = 1, v_0 = 0.9.
  for (const ImpalaTargets* tg : {&on, &off}) {
    EXPECT_NEAR(tg->vs(1, 1), 1.0f, 1e-6);
    EXPECT_NEAR(tg->vs(0, 1), 0.9f, 1e-6);
  }
  // The new episode after the cut is untouched: v_2 = gamma V(x_3) = 0.54.
  EXPECT_NEAR(on.vs(2, 0), 0.54f, 1e-6);
  EXPECT_FLOAT_EQ(on.vs(2, 0), off.vs(2, 0));
}

TEST(ImpalaLossTest, TimeLimitCutStopsTheTraceFromTheNextEpisode) {
  EpisodeEnds e;
  const ImpalaTargets before = e.Targets(true);
  // The next episode changes entirely: its values, its bootstrap and its importance weights.
  e.values[2 * 2 + 0] = -4.0f;
  e.values[3 * 2 + 0] = 9.0f;
  e.batch.behaviour_logits[(2 * 2 + 0) * 2 + e.batch.actions[2 * 2 + 0]] = 2.0f;  // rho = c = pi/mu < 1
  const ImpalaTargets after = e.Targets(true);
  EXPECT_LT(after.log_rhos(2, 0), 0.0f);
  EXPECT_NE(after.vs(2, 0), before.vs(2, 0));
  for (int t = 0; t < 2; ++t) {
    EXPECT_FLOAT_EQ(after.vs(t, 0), before.vs(t, 0)) << t;
    EXPECT_FLOAT_EQ(after.pg_advantages(t, 0), before.pg_advantages(t, 0)) << t;
  }
}

TEST(BatchTest, StacksTimeMajorAndKeepsInitialState) {
  const TrajectoryShape shape{.unroll_length = 2, .height = 1, .width = 2, .channels = 1,
                              .num_actions = 2, .goal_dim = 1, .state_size = 2};
  const BatchShape s{shape, 3};
  TrajectoryBatch batch(s);
  for (int b = 0; b < 3; ++b) {
    std::vector<uint8_t> obs = {uint8_t(10 * b), uint8_t(10 * b + 1), uint8_t(10 * b + 2), uint8_t(10 * b + 3),
                                uint8_t(10 * b + 4), uint8_t(10 * b + 5)};
    std::vector<int32_t> actions = {b, 1 - b % 2};
    std::vector<float> rewards = {0.f, float(b)}, discounts = {1.f, 0.f};
    std::vector<float> logits = {1, 2, 3, 4}, goals = {float(b), float(b) + .5f, float(b) + .75f};
    std::vector<uint8_t> starts = {1, 0, uint8_t(b == 2)}, truncated = {0, uint8_t(b == 2)};
    std::vector<float> state = {float(b), -float(b)};
    batch.SetColumn(b, {.shape = shape,
                        .policy_version = 7 + b,
                        .observations = obs,
                        .actions = actions,
                        .rewards = rewards,
                        .discounts = discounts,
                        .behaviour_logits = logits,
                        .goals = goals,
                        .episode_start = starts,
                        .truncated = truncated,
                        .initial_state = state});
  }
  // Observation (t=2, b=1), first byte: row 2*3+1, 2 bytes per frame.
  EXPECT_EQ(batch.observations[(2 * 3 + 1) * 2], 14);
  EXPECT_EQ(batch.goals[1 * 3 + 2], 2.5f);
  EXPECT_EQ(batch.episode_start[2 * 3 + 2], 1);
  EXPECT_EQ(batch.episode_start[2 * 3 + 1], 0);
  EXPECT_EQ(batch.truncated[1 * 3 + 2], 1);
  EXPECT_EQ(batch.truncated[1 * 3 + 1], 0);
  EXPECT_EQ(batch.rewards[1 * 3 + 2], 2.f);
  EXPECT_EQ(batch.actions[0 * 3 + 2], 2);
  EXPECT_EQ(batch.initial_state[2 * 2 + 1], -2.f);
  EXPECT_EQ(batch.policy_versions[2], 9);
}

}  // namespace
}  // namespace ssc::solver
