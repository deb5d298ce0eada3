// Small synthetic setups for the setter trainer tests: tiny nets, fixed seeds.
#pragma once

#include <cmath>
#include <vector>

#include "common/base/rng.h"
#include "common/models/setter_net.h"
#include "setter_learner/setter_trainer.h"
#include "setter_learner/terms/coverage.h"
#include "setter_learner/terms/desirability.h"
#include "setter_learner/terms/entropy_floor.h"
#include "setter_learner/terms/feasibility.h"
#include "setter_learner/terms/support.h"
#include "setter_learner/terms/validity.h"

namespace ssc::setter::testing {

inline models::SetterNetConfig TinyNet(std::vector<float> low, std::vector<float> high,
                                       models::SetterConditioningKind kind = models::SetterConditioningKind::kNone) {
  models::SetterNetConfig c;
  c.conditioning = kind;
  if (kind == models::SetterConditioningKind::kResize4) c.conditioning_size = 6;
  if (kind == models::SetterConditioningKind::kResnet) {
    c.resnet.height = 6;
    c.resnet.width = 5;
    c.resnet.in_channels = 3;
    c.resnet.channels = {4};
    c.resnet.blocks = 1;
    c.resnet.torso = 8;
  }
  c.flow.goal_dim = static_cast<int>(low.size());
  c.flow.low = std::move(low);
  c.flow.high = std::move(high);
  c.flow.hidden = 16;
  c.flow.blocks = 2;
  c.flow.highway_layers = 1;
  c.flow.feature_dim = c.feature_dim();
  return c;
}

inline models::JudgeConfig TinyJudge(const models::SetterNetConfig& net, int hidden = 32, int layers = 2) {
  models::JudgeConfig j;
  j.goal_dim = net.goal_dim();
  j.feature_dim = net.feature_dim();
  j.feature_scale = 0.1f;
  j.hidden = hidden;
  j.layers = layers;
  return j;
}

// Only the named losses on, a learning rate that makes a few hundred steps enough.
inline SetterOptions OnlyLosses(bool validity, bool feasibility, bool coverage, bool desirability = false) {
  SetterOptions o;
  o.adam.learning_rate = 3e-3f;
  o.term<ValidityOptions>().on = validity;
  o.term<FeasibilityOptions>().on = feasibility;
  o.term<CoverageOptions>().on = coverage;
  o.term<DesirabilityOptions>().on = desirability;
  return o;
}

// The blend form held at a = 1 (the group form alone) whenever the judge gives the batch's
// achieved goals a mean success above 1e-6: how the tests of the group computation run it.
inline void FullBlend(FeasibilityOptions& o) {
  o.form = FeasibilityForm::kBlend;
  o.blend_from = 0.f;
  o.blend_to = 1e-6f;
}

// Validity, feasibility (weight 3, against validity's pull into the room) and coverage, in
// the paper's goal form or the group form (FullBlend): the room tests' setter.
inline SetterOptions RoomOptions(bool group) {
  SetterOptions o = OnlyLosses(true, true, true);
  if (group) FullBlend(o.term<FeasibilityOptions>());
  o.term<FeasibilityOptions>().weight = 3.f;
  return o;
}

// An example with goal g, its conditioning filled for `net` from `rng`.
inline SetterExample MakeExample(const models::SetterNetConfig& net, std::vector<float> goal, bool success, Rng& rng) {
  SetterExample e;
  e.goal = std::move(goal);
  e.success = success;
  e.feasibility = static_cast<float>(rng.Uniform(0.01, 0.99));
  e.conditioning.resize(static_cast<size_t>(net.conditioning_size));
  for (float& v : e.conditioning) v = rng.UniformF();
  e.first_observation.resize(static_cast<size_t>(net.observation_size()));
  for (uint8_t& v : e.first_observation) v = static_cast<uint8_t>(rng.UniformInt(256));
  return e;
}

inline std::vector<float> UniformGoal(const models::SetterNetConfig& net, Rng& rng) {
  std::vector<float> g;
  for (int i = 0; i < net.goal_dim(); ++i)
    g.push_back(static_cast<float>(rng.Uniform(net.flow.low[static_cast<size_t>(i)], net.flow.high[static_cast<size_t>(i)])));
  return g;
}

// `steps` setter steps (TrainSetter) on batches of 64 successful episodes with uniform goals
// whose achieved goals are uniform on a room: g0 in [room_low, room_high], g1 in [0, 1).
// Returns the last step's stats.
inline NamedScalars TrainSetterOnRoom(SetterTrainer& t, const models::SetterNetConfig& net, Rng& rng, int steps,
                                      double room_low, double room_high) {
  NamedScalars last;
  for (int step = 0; step < steps; ++step) {
    std::vector<SetterExample> batch;
    for (int i = 0; i < 64; ++i) {
      SetterExample e = MakeExample(net, UniformGoal(net, rng), true, rng);
      e.has_achieved_goal = true;
      e.achieved_goal = {static_cast<float>(rng.Uniform(room_low, room_high)), rng.UniformF()};
      batch.push_back(std::move(e));
    }
    last = t.TrainSetter(batch);
  }
  return last;
}

// n samples of the trainer's setter, f ~ U(0.01, 0.99) (or fixed f > 0), unconditioned.
struct Samples {
  std::vector<float> goals, log_prob, f;
};
inline Samples SampleSetter(SetterTrainer& t, int n, Rng& rng, float fixed_f = -1.f) {
  const int d = t.net_config().goal_dim();
  Samples s;
  std::vector<float> z(static_cast<size_t>(n * d));
  for (float& v : z) v = static_cast<float>(rng.Normal());
  for (int i = 0; i < n; ++i) s.f.push_back(fixed_f > 0.f ? fixed_f : static_cast<float>(rng.Uniform(0.01, 0.99)));
  s.goals = t.Generate(z, s.f, {}, &s.log_prob);
  return s;
}
inline double Entropy(const Samples& s) {
  double h = 0;
  for (float lp : s.log_prob) h -= lp;
  return h / static_cast<double>(s.log_prob.size());
}

// Sets the judge (TinyJudge layout, layers = 1, hidden >= 2) to J(g) = bias + slope * g0 on
// goals with g0 >= 0: hidden unit 0 carries g0 through the leaky ReLU unchanged.
inline void SetLinearJudge(SetterTrainer& t, float bias, float slope) {
  nn::ParamStore& s = t.judge_store();
  for (float& v : s.values()) v = 0.f;
  const int w0 = s.Find("judge/h0/w"), wo = s.Find("judge/out/w"), bo = s.Find("judge/out/b");
  SSC_CHECK(w0 >= 0 && wo >= 0 && bo >= 0);
  s.value(w0)[0] = 1.f;  // [goal_dim, hidden]: g0 -> unit 0
  s.value(wo)[0] = slope;
  s.value(bo)[0] = bias;
}

// Sets the judge (TinyJudge layout, layers = 1, hidden >= 2) to J(g) = bias + slope |g0 - 0.5|:
// hidden units 0 and 1 carry leaky(g0 - 0.5) and leaky(0.5 - g0), whose sum is 0.8 |g0 - 0.5|
// for the leaky-ReLU slope 0.2.
inline void SetAbsJudge(SetterTrainer& t, float bias, float slope) {
  nn::ParamStore& s = t.judge_store();
  for (float& v : s.values()) v = 0.f;
  const int w0 = s.Find("judge/h0/w"), b0 = s.Find("judge/h0/b"), wo = s.Find("judge/out/w"), bo = s.Find("judge/out/b");
  SSC_CHECK(w0 >= 0 && b0 >= 0 && wo >= 0 && bo >= 0);
  s.value(w0)[0] = 1.f;  // [goal_dim, hidden]: g0 -> units 0 and 1
  s.value(b0)[0] = -0.5f;
  s.value(w0)[1] = -1.f;
  s.value(b0)[1] = 0.5f;
  s.value(wo)[0] = s.value(wo)[1] = slope * 1.25f;
  s.value(bo)[0] = bias;
}

}  // namespace ssc::setter::testing
