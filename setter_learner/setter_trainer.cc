#include "setter_learner/setter_trainer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

#include <fmt/format.h>

#include "common/base/check.h"
#include "common/base/words.h"
#include "setter_learner/setter_metrics.h"

namespace ssc::setter {

using nn::Graph;
using nn::Tensor;

namespace {

Result<float> NonNegative(const Config& cfg, const char* key) {
  const double v = cfg.Float(key);
  if (!(v >= 0.0) || !std::isfinite(v)) return InvalidArgument(std::string(key) + " must be >= 0, got " + std::to_string(v));
  return static_cast<float>(v);
}

Result<FeasibilityForm> ParseFeasibilityForm(const std::string& s) {
  if (s == "goal") return FeasibilityForm::kGoal;
  if (s == "group") return FeasibilityForm::kGroup;
  if (s == "blend") return FeasibilityForm::kBlend;
  return InvalidArgument("setter.feasibility_form '" + s + "' is not one of goal, group, blend");
}

Result<ValidityWeighting> ParseValidityWeighting(const std::string& s) {
  if (s == "achieved") return ValidityWeighting::kAchieved;
  if (s == "inverse_density") return ValidityWeighting::kInverseDensity;
  return InvalidArgument("setter.validity_weighting '" + s + "' is not one of achieved, inverse_density");
}

Result<LossNormalization> ParseNormalization(const std::string& s) {
  if (s == "none") return LossNormalization::kNone;
  if (s == "feasibility") return LossNormalization::kFeasibility;
  if (s == "all") return LossNormalization::kAll;
  return InvalidArgument("setter.loss_normalization '" + s + "' is not one of none, feasibility, all");
}

bool AllFinite(std::span<const float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

float Logit(float f) { return std::log(f / (1.f - f)); }

// log sum_j exp x[k, j] for x [K, M] -> [K, 1], stable: x - log_softmax(x) is that value in
// every column.
Tensor LogSumExpLast(Tensor x) { return nn::Slice(x - nn::LogSoftmax(x), -1, 0, 1); }

// Rows `rows` of x [N, D] (contiguous runs become one slice each).
Tensor SelectRows(Tensor x, std::span<const int> rows) {
  if (static_cast<int64_t>(rows.size()) == x.dim(0)) {
    bool identity = true;
    for (size_t i = 0; i < rows.size(); ++i) identity = identity && rows[i] == static_cast<int>(i);
    if (identity) return x;
  }
  std::vector<Tensor> parts;
  for (size_t i = 0; i < rows.size();) {
    size_t j = i + 1;
    while (j < rows.size() && rows[j] == rows[j - 1] + 1) ++j;
    parts.push_back(nn::Slice(x, 0, rows[i], static_cast<int64_t>(j - i)));
    i = j;
  }
  return parts.size() == 1 ? parts[0] : nn::Concat(parts, 0);
}

std::string Hex(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

constexpr int kValidity = 0, kFeasibility = 1, kCoverage = 2, kDesirability = 3, kNumLosses = 4;

}  // namespace

Result<SetterOptions> SetterOptions::FromConfig(const Config& cfg) {
  SetterOptions o;
  o.adam.learning_rate = static_cast<float>(cfg.Float("setter.learning_rate"));
  o.batch_size = static_cast<int>(cfg.Int("setter.batch_size"));
  o.replay_capacity = static_cast<int>(cfg.Int("setter.replay_capacity"));
  o.replay_ratio = cfg.Float("setter.replay_ratio");
  SSC_ASSIGN_OR_RETURN(o.validity_noise, NonNegative(cfg, "setter.validity_noise"));
  SSC_ASSIGN_OR_RETURN(o.validity_weighting, ParseValidityWeighting(cfg.Str("setter.validity_weighting")));
  o.validity_weight_clip = static_cast<float>(cfg.Float("setter.validity_weight_clip"));
  o.validity = {cfg.Bool("setter.loss_validity"), 0.f};
  o.feasibility = {cfg.Bool("setter.loss_feasibility"), 0.f};
  o.coverage = {cfg.Bool("setter.loss_coverage"), 0.f};
  o.desirability = {cfg.Bool("setter.loss_desirability"), 0.f};
  SSC_ASSIGN_OR_RETURN(o.validity.weight, NonNegative(cfg, "setter.validity_weight"));
  SSC_ASSIGN_OR_RETURN(o.feasibility.weight, NonNegative(cfg, "setter.feasibility_weight"));
  SSC_ASSIGN_OR_RETURN(o.coverage.weight, NonNegative(cfg, "setter.coverage_weight"));
  SSC_ASSIGN_OR_RETURN(o.desirability.weight, NonNegative(cfg, "setter.desirability_weight"));
  SSC_ASSIGN_OR_RETURN(o.feasibility_form, ParseFeasibilityForm(cfg.Str("setter.feasibility_form")));
  o.feasibility_group = static_cast<int>(cfg.Int("setter.feasibility_group"));
  o.blend_from = static_cast<float>(cfg.Float("setter.feasibility_blend_from"));
  o.blend_to = static_cast<float>(cfg.Float("setter.feasibility_blend_to"));
  o.group_from_f = static_cast<float>(cfg.Float("setter.feasibility_group_from_f"));
  o.critic_hidden.clear();
  for (int64_t h : cfg.IntList("setter.critic_hidden")) o.critic_hidden.push_back(static_cast<int>(h));
  o.critic_clip = static_cast<float>(cfg.Float("setter.critic_clip"));
  o.label_smoothing = static_cast<float>(cfg.Float("judge.label_smoothing"));
  SSC_ASSIGN_OR_RETURN(o.loss_normalization, ParseNormalization(cfg.Str("setter.loss_normalization")));
  o.loss_normalization_decay = static_cast<float>(cfg.Float("setter.loss_normalization_decay"));
  SSC_ASSIGN_OR_RETURN(o.entropy_floor_weight, NonNegative(cfg, "setter.entropy_floor_weight"));
  o.entropy_floor_gap = static_cast<float>(cfg.Float("setter.entropy_floor_gap"));
  SSC_ASSIGN_OR_RETURN(o.support_weight, NonNegative(cfg, "setter.support_weight"));
  o.support_radius = static_cast<float>(cfg.Float("setter.support_radius"));
  o.support_memory = static_cast<int>(cfg.Int("setter.support_memory"));
  o.support_outer_radius = static_cast<float>(cfg.Float("setter.support_outer_radius"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status SetterOptions::Validate() const {
  if (!(adam.learning_rate > 0.f)) return InvalidArgument("setter.learning_rate must be > 0");
  if (batch_size < 1) return InvalidArgument("setter.batch_size must be >= 1, got " + std::to_string(batch_size));
  if (replay_capacity < 1)
    return InvalidArgument("setter.replay_capacity must be >= 1, got " + std::to_string(replay_capacity));
  if (!(replay_ratio > 0.0)) return InvalidArgument("setter.replay_ratio must be > 0");
  if (!(validity_noise >= 0.f && validity_noise < 1.f)) return InvalidArgument("setter.validity_noise must be in [0, 1)");
  if (!(validity_weight_clip >= 1.f) || !std::isfinite(validity_weight_clip))
    return InvalidArgument("setter.validity_weight_clip must be a finite number >= 1, got " + std::to_string(validity_weight_clip));
  for (const LossSwitch* s : {&validity, &feasibility, &coverage, &desirability})
    if (!(s->weight >= 0.f) || !std::isfinite(s->weight)) return InvalidArgument("setter loss weights must be >= 0");
  if (feasibility_group < 1)
    return InvalidArgument("setter.feasibility_group must be >= 1, got " + std::to_string(feasibility_group));
  if (!(blend_from >= 0.f && blend_from < blend_to && blend_to <= 1.f))
    return InvalidArgument("setter.feasibility_blend_from and _to must satisfy 0 <= from < to <= 1, got " +
                           std::to_string(blend_from) + " and " + std::to_string(blend_to));
  if (critic_hidden.empty()) return InvalidArgument("setter.critic_hidden is empty");
  for (int h : critic_hidden)
    if (h < 1) return InvalidArgument("setter.critic_hidden widths must be >= 1, got " + std::to_string(h));
  if (!(critic_clip > 0.f)) return InvalidArgument("setter.critic_clip must be > 0");
  if (!(label_smoothing >= 0.f && label_smoothing < 1.f)) return InvalidArgument("judge.label_smoothing must be in [0, 1)");
  if (!(loss_normalization_decay >= 0.f && loss_normalization_decay < 1.f))
    return InvalidArgument("setter.loss_normalization_decay must be in [0, 1)");
  if (!(entropy_floor_weight >= 0.f)) return InvalidArgument("setter.entropy_floor_weight must be >= 0");
  if (!std::isfinite(entropy_floor_gap)) return InvalidArgument("setter.entropy_floor_gap must be finite");
  if (!(support_weight >= 0.f) || !std::isfinite(support_weight))
    return InvalidArgument("setter.support_weight must be a finite number >= 0");
  if (!(support_radius > 0.f && support_radius <= 1.f))
    return InvalidArgument("setter.support_radius must be in (0, 1], got " + std::to_string(support_radius));
  if (support_outer_radius != 0.f && !(support_outer_radius > support_radius && support_outer_radius <= 2.f))
    return InvalidArgument("setter.support_outer_radius must be 0 (no band) or in (setter.support_radius, 2], got " +
                           std::to_string(support_outer_radius) + " with setter.support_radius " + std::to_string(support_radius));
  if (support_memory < 1 || support_memory > 65536)
    return InvalidArgument("setter.support_memory must be in [1, 65536], got " + std::to_string(support_memory));
  return Status::Ok();
}

namespace {
const models::JudgeConfig& CheckedJudge(const models::JudgeConfig& j, const models::SetterNetConfig& net) {
  SSC_CHECK_EQ(j.goal_dim, net.goal_dim());
  SSC_CHECK_EQ(j.feature_dim, net.feature_dim());
  return j;
}
const SetterOptions& CheckedOptions(const SetterOptions& o) {
  const Status s = o.Validate();
  SSC_CHECK_MSG(s.ok(), s.message());
  return o;
}
}  // namespace

SetterTrainer::SetterTrainer(const models::SetterNetConfig& net, const models::JudgeConfig& judge,
                             const SetterOptions& options, uint64_t seed)
    : net_config_(net),
      options_(CheckedOptions(options)),
      features_(net, cond_store_, "conditioning"),
      flow_(net.flow, flow_store_, "setter"),
      judge_(CheckedJudge(judge, net), judge_store_, "judge"),
      rng_(DeriveSeed(seed, 100)) {
  if (options.desirability.on) {
    models::CriticConfig cc;
    cc.goal_dim = net.goal_dim();
    cc.hidden = options.critic_hidden;
    cc.clip = options.critic_clip;
    critic_ = std::make_unique<models::WassersteinCritic>(cc, critic_store_, "critic");
  }
  loss_magnitude_ = state_store_.Add("trainer/loss_magnitude", {kNumLosses}, nn::Init::Zeros());
  blend_ = state_store_.Add("trainer/feasibility_blend", {1}, nn::Init::Zeros());
  if (options.support_weight > 0.f) {
    SSC_CHECK_MSG(net.conditioning == models::SetterConditioningKind::kNone,
                  "setter.support_weight > 0 needs setter.conditioning=none");
    support_memory_ = state_store_.Add("trainer/support_memory", {options.support_memory, net.goal_dim()}, nn::Init::Zeros());
    support_fill_ = state_store_.Add("trainer/support_fill", {2}, nn::Init::Zeros());
  }
  cond_store_.Initialize(DeriveSeed(seed, 1));
  flow_store_.Initialize(DeriveSeed(seed, 2));
  judge_store_.Initialize(DeriveSeed(seed, 3));
  critic_store_.Initialize(DeriveSeed(seed, 4));
  state_store_.Initialize(0);
  if (critic_) critic_->ClipParameters();
  const bool resnet = cond_store_.size() > 0;
  judge_opt_ = std::make_unique<nn::Adam>(judge_store_, options.adam);
  groups_.push_back({"judge", &judge_store_, judge_opt_.get()});
  if (resnet) {
    judge_cond_opt_ = std::make_unique<nn::Adam>(cond_store_, options.adam);
    groups_.push_back({"judge_conditioning", &cond_store_, judge_cond_opt_.get()});
  }
  setter_opt_ = std::make_unique<nn::Adam>(flow_store_, options.adam);
  groups_.push_back({"setter", &flow_store_, setter_opt_.get()});
  if (resnet) {
    setter_cond_opt_ = std::make_unique<nn::Adam>(cond_store_, options.adam);
    groups_.push_back({"setter_conditioning", &cond_store_, setter_cond_opt_.get()});
  }
  if (critic_) {
    critic_opt_ = std::make_unique<nn::Adam>(critic_store_, options.adam);
    groups_.push_back({"critic", &critic_store_, critic_opt_.get()});
  }
  publish_hash_ = nn::LayoutHash(CombinedLayout(/*publish_only=*/true));
  for (int i = 0; i < net.goal_dim(); ++i)
    uniform_entropy_ += std::log(static_cast<double>(net.flow.high[static_cast<size_t>(i)]) -
                                 net.flow.low[static_cast<size_t>(i)]);
}

std::vector<float> InverseDensityWeights(std::span<const float> log_q, float clip) {
  std::vector<float> w(log_q.size());
  if (w.empty()) return w;
  // exp(-log q - max(-log q)): the largest weight is 1 before normalising, so nothing overflows.
  float top = -log_q[0];
  for (float v : log_q) top = std::max(top, -v);
  const auto normalise = [&w] {
    double sum = 0;
    for (float v : w) sum += v;
    const float scale = static_cast<float>(static_cast<double>(w.size()) / sum);
    for (float& v : w) v *= scale;
  };
  for (size_t i = 0; i < w.size(); ++i) w[i] = std::exp(-log_q[i] - top);
  normalise();
  for (float& v : w) v = std::min(v, clip);
  normalise();
  return w;
}

Result<std::unique_ptr<SetterTrainer>> SetterTrainer::Create(const Config& config, const models::SetterEnvSpec& spec,
                                                             uint64_t seed) {
  SSC_ASSIGN_OR_RETURN(models::SetterNetConfig net, models::SetterNetConfig::FromConfig(config, spec));
  SSC_ASSIGN_OR_RETURN(models::JudgeConfig judge, models::JudgeConfig::FromConfig(config, net.goal_dim(), net.feature_dim()));
  SSC_ASSIGN_OR_RETURN(SetterOptions options, SetterOptions::FromConfig(config));
  if (options.support_weight > 0.f && net.conditioning != models::SetterConditioningKind::kNone)
    return InvalidArgument("setter.support_weight > 0 needs setter.conditioning=none (its memory of achieved goals is "
                           "one region for every episode), got setter.conditioning=" + config.Str("setter.conditioning"));
  return std::make_unique<SetterTrainer>(net, judge, options, seed);
}

Status SetterTrainer::Validate(const SetterExample& e) const {
  const size_t d = static_cast<size_t>(net_config_.goal_dim());
  if (e.goal.size() != d || !AllFinite(e.goal))
    return InvalidArgument("setter example goal has " + std::to_string(e.goal.size()) + " values (or a non-finite one), expected " +
                           std::to_string(d) + " finite");
  if (!(e.feasibility >= 0.f && e.feasibility <= 1.f))
    return InvalidArgument("setter example feasibility " + std::to_string(e.feasibility) + " is not in [0, 1]");
  if (e.has_achieved_goal && (e.achieved_goal.size() != d || !AllFinite(e.achieved_goal)))
    return InvalidArgument("setter example achieved goal has " + std::to_string(e.achieved_goal.size()) +
                           " values (or a non-finite one), expected " + std::to_string(d) + " finite");
  if (net_config_.conditioning == models::SetterConditioningKind::kResize4 &&
      (static_cast<int>(e.conditioning.size()) != net_config_.conditioning_size || !AllFinite(e.conditioning)))
    return InvalidArgument("setter example conditioning has " + std::to_string(e.conditioning.size()) +
                           " floats, expected " + std::to_string(net_config_.conditioning_size) + " finite (resize4)");
  if (net_config_.conditioning == models::SetterConditioningKind::kResnet &&
      static_cast<int64_t>(e.first_observation.size()) != net_config_.observation_size())
    return InvalidArgument("setter example first observation has " + std::to_string(e.first_observation.size()) +
                           " bytes, expected " + std::to_string(net_config_.observation_size()) + " (resnet)");
  if (options_.desirability.on && (e.desired_goal.size() != d || !AllFinite(e.desired_goal)))
    return InvalidArgument("desirability is on but the setter example's desired goal has " +
                           std::to_string(e.desired_goal.size()) + " values (or a non-finite one), expected " +
                           std::to_string(d) + " finite");
  return Status::Ok();
}

void SetterTrainer::GatherConditioning(std::span<const SetterExample> rows, int64_t n) {
  columns_.floats.clear();
  columns_.obs.clear();
  if (net_config_.feature_dim() == 0) return;
  SSC_CHECK_EQ(static_cast<int64_t>(rows.size()), n);
  for (const SetterExample& e : rows) {
    if (net_config_.conditioning == models::SetterConditioningKind::kResize4) {
      SSC_CHECK_EQ(static_cast<int>(e.conditioning.size()), net_config_.conditioning_size);
      columns_.floats.insert(columns_.floats.end(), e.conditioning.begin(), e.conditioning.end());
    } else {
      SSC_CHECK_EQ(static_cast<int64_t>(e.first_observation.size()), net_config_.observation_size());
      columns_.obs.insert(columns_.obs.end(), e.first_observation.begin(), e.first_observation.end());
    }
  }
}

void SetterTrainer::Gather(std::span<const SetterExample> batch) {
  SSC_CHECK_MSG(!batch.empty(), "setter step on an empty batch");
  const size_t d = static_cast<size_t>(net_config_.goal_dim());
  Columns& c = columns_;
  c.n = static_cast<int64_t>(batch.size());
  c.goals.clear();
  c.labels.clear();
  c.feasibility.clear();
  c.desired.clear();
  c.achieved.clear();
  c.achieved_rows.clear();
  for (size_t i = 0; i < batch.size(); ++i) {
    const SetterExample& e = batch[i];
    SSC_CHECK_EQ(e.goal.size(), d);
    c.goals.insert(c.goals.end(), e.goal.begin(), e.goal.end());
    c.labels.push_back(e.success ? 1.f : 0.f);
    c.feasibility.push_back(e.feasibility);
    if (e.has_achieved_goal) {
      SSC_CHECK_EQ(e.achieved_goal.size(), d);
      c.achieved.insert(c.achieved.end(), e.achieved_goal.begin(), e.achieved_goal.end());
      c.achieved_rows.push_back(static_cast<int>(i));
    }
    if (options_.desirability.on) {
      SSC_CHECK_EQ(e.desired_goal.size(), d);
      c.desired.insert(c.desired.end(), e.desired_goal.begin(), e.desired_goal.end());
    }
  }
  GatherConditioning(batch, c.n);
}

Tensor SetterTrainer::Features(int64_t n) { return features_.Compute(graph_, n, columns_.floats, columns_.obs); }

JudgeStepStats SetterTrainer::TrainJudge(std::span<const SetterExample> batch) {
  Gather(batch);
  const int64_t n = columns_.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  judge_store_.ZeroGrad();
  cond_store_.ZeroGrad();
  const Tensor logits = judge_.Logit(graph_, graph_.Constant({n, d}, columns_.goals), Features(n));
  std::vector<float> targets(columns_.labels);
  const float eps = options_.label_smoothing;
  for (float& t : targets) t = t * (1.f - eps) + 0.5f * eps;
  const Tensor loss = nn::Mean(nn::SigmoidCrossEntropyWithLogits(logits, graph_.Constant({n, 1}, targets)));
  JudgeStepStats st;
  st.loss = loss.item();
  const std::vector<float> lv(logits.data(), logits.data() + n);
  int correct = 0;
  double sum_logit = 0, sum_label = 0;
  for (int64_t i = 0; i < n; ++i) {
    correct += (lv[static_cast<size_t>(i)] > 0.f) == (columns_.labels[static_cast<size_t>(i)] > 0.5f);
    sum_logit += lv[static_cast<size_t>(i)];
    sum_label += columns_.labels[static_cast<size_t>(i)];
  }
  st.accuracy = static_cast<float>(correct) / static_cast<float>(n);
  st.mean_logit = static_cast<float>(sum_logit / static_cast<double>(n));
  st.success_rate = static_cast<float>(sum_label / static_cast<double>(n));
  if (const auto auc = BinaryAuc(lv, columns_.labels)) st.auc = static_cast<float>(*auc);
  graph_.Backward(loss);
  judge_opt_->Step(judge_store_);
  if (judge_cond_opt_) judge_cond_opt_->Step(cond_store_);
  return st;
}

float SetterTrainer::TrainCritic(std::span<const SetterExample> batch) {
  SSC_CHECK_MSG(critic_ != nullptr, "TrainCritic with setter.loss_desirability off");
  Gather(batch);
  const int64_t n = columns_.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  critic_store_.ZeroGrad();
  Tensor setter_goals;
  {
    nn::NoGradGuard no_grad(graph_);
    std::vector<float> z(static_cast<size_t>(n * d)), f(static_cast<size_t>(n));
    for (float& v : z) v = static_cast<float>(rng_.Normal());
    for (float& v : f) v = models::SampleFeasibility(rng_);
    setter_goals = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, f), Features(n)).value;
  }
  // Paper section 3.3: L_disc = E_desired[D(g)] - E_setter[D(S(z,f))]. Minimising it makes D
  // low on desired goals and high on the setter's, so the setter's beta * E[D(S)] pulls it
  // toward the desired distribution; -L_disc estimates the Wasserstein distance.
  const Tensor loss = nn::Mean(critic_->Score(graph_, graph_.Constant({n, d}, columns_.desired))) -
                      nn::Mean(critic_->Score(graph_, setter_goals));
  const float wasserstein = -loss.item();
  graph_.Backward(loss);
  critic_opt_->Step(critic_store_);
  critic_->ClipParameters();  // before the setter step (appendix A)
  return wasserstein;
}

SetterLossStats SetterTrainer::TrainSetter(std::span<const SetterExample> batch) {
  Gather(batch);
  const int64_t n = columns_.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  flow_store_.ZeroGrad();
  cond_store_.ZeroGrad();
  const Tensor features = Features(n);
  SetterLossStats st;
  // The weight of the group form in the feasibility loss: 0 (goal), 1 (group), or the blend's
  // ramp on the judge's mean success on the achieved goals (kept, and checkpointed, from the
  // last step when the batch has none).
  float a = options_.feasibility_form == FeasibilityForm::kGroup ? 1.f : 0.f;
  if (options_.feasibility.on && options_.feasibility_form == FeasibilityForm::kBlend) {
    float& blend = state_store_.value(blend_)[0];
    if (!columns_.achieved_rows.empty()) {
      nn::NoGradGuard no_grad(graph_);
      const int64_t m = static_cast<int64_t>(columns_.achieved_rows.size());
      const Tensor fe = features.valid() ? SelectRows(features, columns_.achieved_rows) : Tensor();
      const float mastery =
          nn::Mean(nn::Sigmoid(judge_.Logit(graph_, graph_.Constant({m, d}, columns_.achieved), fe))).item();
      st.achieved_feasibility = mastery;
      blend = std::clamp((mastery - options_.blend_from) / (options_.blend_to - options_.blend_from), 0.f, 1.f);
    }
    a = blend;
    st.blend = a;
  }
  // Group form (a > 0): rows [k G, (k + 1) G) share f and the episode of row k G (the last
  // n mod G rows keep their own and take no part in the group loss). Goal form: G = 1.
  const int64_t group = a > 0.f ? std::min<int64_t>(options_.feasibility_group, n) : 1;
  const int64_t groups = n / group, grouped = groups * group;
  std::vector<int> leader(static_cast<size_t>(n));  // row i takes its f and episode from row leader[i]
  for (int64_t i = 0; i < n; ++i) leader[static_cast<size_t>(i)] = static_cast<int>(i < grouped ? i / group * group : i);
  std::vector<float> z(static_cast<size_t>(n * d)), f(static_cast<size_t>(n)), logit_f(static_cast<size_t>(n));
  for (float& v : z) v = static_cast<float>(rng_.Normal());
  for (size_t i = 0; i < f.size(); ++i) {
    const size_t l = static_cast<size_t>(leader[i]);
    f[i] = l == i ? models::SampleFeasibility(rng_) : f[l];
    logit_f[i] = Logit(f[i]);
  }
  const Tensor gen_features = group > 1 && features.valid() ? SelectRows(features, leader) : features;
  const auto gen = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, f), gen_features);
  const Tensor mean_log_prob = nn::Mean(gen.log_prob);
  st.entropy = -mean_log_prob.item();

  std::array<Tensor, kNumLosses> losses;
  if (options_.validity.on) {
    // The rows the validity loss fits (validity_weighting, setter_trainer.h) and their achieved goals.
    const bool weighted = options_.validity_weighting == ValidityWeighting::kInverseDensity;
    std::vector<int> rows;
    std::vector<float> noisy;
    for (size_t k = 0; k < columns_.achieved_rows.size(); ++k) {
      const int row = columns_.achieved_rows[k];
      if (weighted && columns_.labels[static_cast<size_t>(row)] < 0.5f) continue;
      rows.push_back(row);
      noisy.insert(noisy.end(), columns_.achieved.begin() + static_cast<std::ptrdiff_t>(k * static_cast<size_t>(d)),
                   columns_.achieved.begin() + static_cast<std::ptrdiff_t>((k + 1) * static_cast<size_t>(d)));
    }
    if (!rows.empty()) {
      const int64_t m = static_cast<int64_t>(rows.size());
      const Tensor fe = features.valid() ? SelectRows(features, rows) : Tensor();
      std::vector<float> weights;
      if (weighted) {
        std::vector<float> goals, fq;
        for (int row : rows) {
          goals.insert(goals.end(), columns_.goals.begin() + static_cast<std::ptrdiff_t>(row * d),
                       columns_.goals.begin() + static_cast<std::ptrdiff_t>((row + 1) * d));
          fq.push_back(std::clamp(columns_.feasibility[static_cast<size_t>(row)], 1e-3f, 1.f - 1e-3f));
        }
        std::vector<float> log_q(static_cast<size_t>(m));
        {
          nn::NoGradGuard no_grad(graph_);
          const Tensor lq = flow_.Invert(graph_, graph_.Constant({m, d}, goals), graph_.Constant({m, 1}, fq), fe).log_prob;
          std::copy(lq.data(), lq.data() + m, log_q.begin());
        }
        weights = InverseDensityWeights(log_q, options_.validity_weight_clip);
        double sw = 0, sw2 = 0;
        for (float w : weights) sw += w, sw2 += static_cast<double>(w) * w;
        st.validity_ess = static_cast<float>(sw * sw / (static_cast<double>(m) * sw2));
      }
      for (size_t i = 0; i < noisy.size(); ++i) {
        const size_t k = i % static_cast<size_t>(d);
        const float range = net_config_.flow.high[k] - net_config_.flow.low[k];
        noisy[i] += static_cast<float>(rng_.Uniform(0.0, static_cast<double>(options_.validity_noise * range)));
      }
      std::vector<float> fv(static_cast<size_t>(m));
      for (float& v : fv) v = models::SampleFeasibility(rng_);
      const auto inv = flow_.Invert(graph_, graph_.Constant({m, d}, noisy), graph_.Constant({m, 1}, fv), fe);
      losses[kValidity] = weighted ? -nn::Mean(inv.log_prob * graph_.Constant({m, 1}, weights)) : -nn::Mean(inv.log_prob);
      st.validity_samples = static_cast<int>(m);
    }
  }
  if (options_.feasibility.on) {
    const Tensor j = judge_.Logit(graph_, gen.value, gen_features);
    const auto goal_sq = [&] { return nn::Square(j - graph_.Constant({n, 1}, logit_f)); };  // per row
    const auto goal_loss = [&] { return nn::Mean(goal_sq()); };
    if (group == 1) {
      losses[kFeasibility] = goal_loss();
    } else {  // a > 0
      // logit of the group's mean success m = log m - log(1 - m), each term a log-mean-exp
      // of log sigmoid(+-J): finite however saturated the judge is.
      const Tensor jg = nn::Reshape(nn::Slice(j, 0, 0, grouped), {groups, group});
      const Tensor logit_mean = LogSumExpLast(nn::LogSigmoid(jg)) - LogSumExpLast(nn::LogSigmoid(nn::Neg(jg)));
      std::vector<float> target(static_cast<size_t>(groups));
      for (int64_t k = 0; k < groups; ++k) target[static_cast<size_t>(k)] = logit_f[static_cast<size_t>(k * group)];
      const Tensor group_sq = nn::Square(logit_mean - graph_.Constant({groups, 1}, target));
      if (options_.group_from_f <= 0.f) {
        const Tensor group_loss = nn::Mean(group_sq);
        losses[kFeasibility] = a < 1.f ? goal_loss() * (1.f - a) + group_loss * a : group_loss;
      } else {
        // Each group's weight on the group form: a, or 0 when its f is below group_from_f
        // (its rows then take the goal form alone); the n mod G ungrouped rows keep 1 - a.
        std::vector<float> wg(static_cast<size_t>(groups)), wr(static_cast<size_t>(n), 1.f - a);
        for (int64_t k = 0; k < groups; ++k) {
          const float w = f[static_cast<size_t>(k * group)] < options_.group_from_f ? 0.f : a;
          wg[static_cast<size_t>(k)] = w;
          for (int64_t i = k * group; i < (k + 1) * group; ++i) wr[static_cast<size_t>(i)] = 1.f - w;
        }
        losses[kFeasibility] = nn::Mean(goal_sq() * graph_.Constant({n, 1}, wr)) +
                               nn::Mean(group_sq * graph_.Constant({groups, 1}, wg));
      }
    }
  }
  if (options_.coverage.on) losses[kCoverage] = mean_log_prob;
  if (options_.desirability.on) losses[kDesirability] = nn::Mean(critic_->Score(graph_, gen.value));

  const std::array<const LossSwitch*, kNumLosses> switches = {&options_.validity, &options_.feasibility,
                                                             &options_.coverage, &options_.desirability};
  float* magnitude = state_store_.value(loss_magnitude_);
  const float decay = options_.loss_normalization_decay;
  Tensor total;
  for (int k = 0; k < kNumLosses; ++k) {
    if (!losses[static_cast<size_t>(k)].valid()) continue;
    const float value = losses[static_cast<size_t>(k)].item();
    const float size = std::abs(value);
    magnitude[k] = magnitude[k] == 0.f ? size : decay * magnitude[k] + (1.f - decay) * size;
    const bool normalise = options_.loss_normalization == LossNormalization::kAll ||
                           (options_.loss_normalization == LossNormalization::kFeasibility && k == kFeasibility);
    const float scale = normalise ? std::max(1.f, magnitude[k]) : 1.f;
    const Tensor term = losses[static_cast<size_t>(k)] * (switches[static_cast<size_t>(k)]->weight / scale);
    total = total.valid() ? total + term : term;
  }
  st.validity = losses[kValidity].valid() ? std::optional<float>(losses[kValidity].item()) : std::nullopt;
  st.feasibility = losses[kFeasibility].valid() ? std::optional<float>(losses[kFeasibility].item()) : std::nullopt;
  st.coverage = losses[kCoverage].valid() ? std::optional<float>(losses[kCoverage].item()) : std::nullopt;
  st.desirability = losses[kDesirability].valid() ? std::optional<float>(losses[kDesirability].item()) : std::nullopt;
  if (options_.entropy_floor_weight > 0.f) {
    // H_min - H = H_min + mean log p: a squared hinge that only acts below the floor.
    const float h_min = static_cast<float>(uniform_entropy_) - options_.entropy_floor_gap;
    const Tensor penalty = nn::Square(nn::Relu(mean_log_prob + h_min));
    st.entropy_floor = penalty.item();
    const Tensor term = penalty * options_.entropy_floor_weight;
    total = total.valid() ? total + term : term;
  }
  if (options_.support_weight > 0.f) {
    const Tensor barrier = SupportBarrier(gen.value, st);
    if (barrier.valid()) {
      const Tensor term = barrier * options_.support_weight;
      total = total.valid() ? total + term : term;
    }
  }
  if (!total.valid()) return st;  // nothing enabled this step (e.g. validity only, no sample)
  st.total = total.item();
  graph_.Backward(total);
  setter_opt_->Step(flow_store_);
  if (setter_cond_opt_) setter_cond_opt_->Step(cond_store_);
  return st;
}

Tensor SetterTrainer::SupportBarrier(Tensor goals, SetterLossStats& st) {
  const int d = net_config_.goal_dim();
  const int64_t cap = options_.support_memory;
  float* memory = state_store_.value(support_memory_);
  float* fill = state_store_.value(support_fill_);  // {held, next}: integers <= 65536, exact in float
  const std::vector<float>& low = net_config_.flow.low;
  std::vector<float> inv_range(static_cast<size_t>(d));
  for (size_t k = 0; k < inv_range.size(); ++k) inv_range[k] = 1.f / (net_config_.flow.high[k] - low[k]);
  int64_t held = static_cast<int64_t>(fill[0]), next = static_cast<int64_t>(fill[1]);
  const float* achieved = columns_.achieved.data();
  for (size_t r = 0; r < columns_.achieved_rows.size(); ++r, achieved += d) {
    for (int k = 0; k < d; ++k) memory[next * d + k] = (achieved[k] - low[static_cast<size_t>(k)]) * inv_range[static_cast<size_t>(k)];
    next = (next + 1) % cap;
    held = std::min(held + 1, cap);
  }
  fill[0] = static_cast<float>(held);
  fill[1] = static_cast<float>(next);
  if (held == 0) return Tensor();
  const int64_t n = goals.dim(0);
  const Tensor u = (goals - graph_.Constant({1, d}, low)) * graph_.Constant({1, d}, inv_range);
  // The nearest remembered goal of each sample (no gradient through the choice).
  std::vector<float> nearest(static_cast<size_t>(n * d));
  const float* ud = u.data();
  for (int64_t i = 0; i < n; ++i) {
    float best = std::numeric_limits<float>::infinity();
    int64_t arg = 0;
    for (int64_t j = 0; j < held; ++j) {
      float dist = 0.f;
      for (int k = 0; k < d; ++k) {
        const float diff = ud[i * d + k] - memory[j * d + k];
        dist += diff * diff;
      }
      if (dist < best) best = dist, arg = j;
    }
    std::copy(memory + arg * d, memory + (arg + 1) * d, nearest.begin() + i * d);
  }
  const float r2 = options_.support_radius * options_.support_radius;
  Tensor q = nn::SumLast(nn::Square(u - graph_.Constant({n, d}, nearest)));
  int64_t outside = 0;
  for (int64_t i = 0; i < n; ++i) outside += q.data()[i] > r2;
  if (options_.support_outer_radius > 0.f) {
    // min(q, c - q) = q - 2 relu(q - c / 2) with c = r^2 + R^2: the band's tent in q.
    const float c = r2 + options_.support_outer_radius * options_.support_outer_radius;
    q = q - nn::Relu(q - 0.5f * c) * 2.f;
  }
  const Tensor excess = nn::Relu(q * (1.f / r2) - 1.f);
  const Tensor barrier = nn::Mean(excess);
  st.support = barrier.item();
  st.support_outside = static_cast<float>(outside) / static_cast<float>(n);
  return barrier;
}

SetterStepStats SetterTrainer::Step(std::span<const SetterExample> batch) {
  SetterStepStats st;
  st.judge = TrainJudge(batch);
  if (critic_) st.wasserstein = TrainCritic(batch);
  st.setter = TrainSetter(batch);
  st.step = ++steps_;
  return st;
}

std::vector<float> SetterTrainer::Generate(std::span<const float> z, std::span<const float> f,
                                           std::span<const SetterExample> conditioning, std::vector<float>* log_prob) {
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(f.size());
  SSC_CHECK_EQ(static_cast<int64_t>(z.size()), n * d);
  GatherConditioning(conditioning, n);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const auto out = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, f), Features(n));
  if (log_prob) log_prob->assign(out.log_prob.data(), out.log_prob.data() + n);
  return std::vector<float>(out.value.data(), out.value.data() + n * d);
}

std::vector<float> SetterTrainer::LogProb(std::span<const float> goals, std::span<const float> f,
                                          std::span<const SetterExample> conditioning) {
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(f.size());
  SSC_CHECK_EQ(static_cast<int64_t>(goals.size()), n * d);
  GatherConditioning(conditioning, n);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const auto out = flow_.Invert(graph_, graph_.Constant({n, d}, goals), graph_.Constant({n, 1}, f), Features(n));
  return std::vector<float>(out.log_prob.data(), out.log_prob.data() + n);
}

std::vector<float> SetterTrainer::JudgeLogits(std::span<const float> goals, std::span<const SetterExample> conditioning) {
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(goals.size()) / d;
  SSC_CHECK_EQ(static_cast<int64_t>(goals.size()), n * d);
  GatherConditioning(conditioning, n);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const Tensor out = judge_.Logit(graph_, graph_.Constant({n, d}, goals), Features(n));
  return std::vector<float>(out.data(), out.data() + n);
}

std::vector<float> SetterTrainer::CriticScores(std::span<const float> goals) {
  SSC_CHECK_MSG(critic_ != nullptr, "CriticScores with setter.loss_desirability off");
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(goals.size()) / d;
  SSC_CHECK_EQ(static_cast<int64_t>(goals.size()), n * d);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const Tensor out = critic_->Score(graph_, graph_.Constant({n, d}, goals));
  return std::vector<float>(out.data(), out.data() + n);
}

Result<std::vector<float>> SetterTrainer::DensityGrid(int n, std::span<const float> fs,
                                                      const SetterExample* conditioning) {
  if (net_config_.goal_dim() != 2)
    return FailedPrecondition("density grid needs goal dimension 2, got " + std::to_string(net_config_.goal_dim()));
  if (n < 1) return InvalidArgument("density grid size must be >= 1, got " + std::to_string(n));
  const int fd = net_config_.feature_dim();
  if (fd > 0 && conditioning == nullptr) return InvalidArgument("a conditioned setter's density grid needs an episode");
  if (fd > 0) SSC_RETURN_IF_ERROR(Validate(*conditioning).WithContext("density grid episode"));
  const int64_t cells = static_cast<int64_t>(n) * n;
  const auto& lo = net_config_.flow.low;
  const auto& hi = net_config_.flow.high;
  std::vector<float> goals(static_cast<size_t>(2 * cells));
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      const size_t k = static_cast<size_t>(iy) * static_cast<size_t>(n) + static_cast<size_t>(ix);
      goals[2 * k] = lo[0] + (static_cast<float>(ix) + 0.5f) * (hi[0] - lo[0]) / static_cast<float>(n);
      goals[2 * k + 1] = lo[1] + (static_cast<float>(iy) + 0.5f) * (hi[1] - lo[1]) / static_cast<float>(n);
    }
  std::vector<float> out;
  out.reserve(static_cast<size_t>(cells) * fs.size());
  std::vector<float> feature_rows;
  if (fd > 0) {
    // The episode's features once, repeated for every cell (a ResNet over cells copies of one frame would be waste).
    GatherConditioning(std::span<const SetterExample>(conditioning, 1), 1);
    graph_.Reset();
    nn::NoGradGuard no_grad(graph_);
    const Tensor one = Features(1);
    for (int64_t k = 0; k < cells; ++k) feature_rows.insert(feature_rows.end(), one.data(), one.data() + fd);
  }
  for (float f : fs) {
    if (!(f > 0.f && f < 1.f)) return InvalidArgument("density grid feasibility must be in (0, 1), got " + std::to_string(f));
    graph_.Reset();
    nn::NoGradGuard no_grad(graph_);
    const Tensor features = fd > 0 ? graph_.Constant({cells, fd}, feature_rows) : Tensor();
    const auto inv = flow_.Invert(graph_, graph_.Constant({cells, 2}, goals), graph_.Full({cells, 1}, f), features);
    for (int64_t k = 0; k < cells; ++k) out.push_back(std::exp(inv.log_prob.data()[k]));
  }
  return out;
}

std::span<const float> SetterTrainer::loss_magnitudes() const {
  return {state_store_.values().data() + state_store_.entry(loss_magnitude_).offset, static_cast<size_t>(kNumLosses)};
}

std::vector<nn::ParamStore*> SetterTrainer::Stores() {
  return {&cond_store_, &flow_store_, &judge_store_, &critic_store_, &state_store_};
}
std::vector<const nn::ParamStore*> SetterTrainer::Stores() const {
  return {&cond_store_, &flow_store_, &judge_store_, &critic_store_, &state_store_};
}

std::vector<nn::ParamEntry> SetterTrainer::CombinedLayout(bool publish_only) const {
  // The published part first, in SetterNet's order: conditioning, then flow.
  std::vector<const nn::ParamStore*> stores = Stores();
  if (publish_only) stores.resize(2);
  std::vector<nn::ParamEntry> out;
  int64_t offset = 0;
  for (const nn::ParamStore* s : stores)
    for (const nn::ParamEntry& e : s->entries()) {
      out.push_back(e);
      out.back().offset = offset;
      offset += e.shape.size();
    }
  return out;
}

std::vector<float> SetterTrainer::PublishBlob() const {
  std::vector<float> blob(cond_store_.values().begin(), cond_store_.values().end());
  blob.insert(blob.end(), flow_store_.values().begin(), flow_store_.values().end());
  return blob;
}

nn::Checkpoint SetterTrainer::MakeCheckpoint() const {
  nn::Checkpoint ckpt;
  ckpt.layout = CombinedLayout(/*publish_only=*/false);
  ckpt.layout_hash = nn::LayoutHash(ckpt.layout);
  for (const nn::ParamStore* s : Stores()) ckpt.params.insert(ckpt.params.end(), s->values().begin(), s->values().end());
  ckpt.optimizer_kind = "adam";
  ckpt.optimizer_steps = setter_opt_->steps();
  for (const Group& g : groups_) {
    const std::vector<float> slots = g.adam->StateSlots();
    ckpt.optimizer_slots.insert(ckpt.optimizer_slots.end(), slots.begin(), slots.end());
    ckpt.counters["adam_steps/" + g.name] = g.adam->steps();
  }
  ckpt.counters["setter_steps"] = steps_;
  ckpt.rng = rng_.GetState();
  ckpt.metadata = ConstantsMetadata();
  return ckpt;
}

std::string SetterTrainer::ConstantsMetadata() const {
  return fmt::format("setter {} judge.feature_scale={:.9g}", flow_.config().ConstantsText(),
                     static_cast<double>(judge_.config().feature_scale));
}

Status SetterTrainer::Restore(const nn::Checkpoint& ckpt) {
  const std::vector<nn::ParamEntry> layout = CombinedLayout(/*publish_only=*/false);
  const uint64_t hash = nn::LayoutHash(layout);
  if (ckpt.layout_hash != hash) {
    std::string detail;
    for (size_t i = 0; i < std::min(layout.size(), ckpt.layout.size()) && detail.empty(); ++i)
      if (layout[i].name != ckpt.layout[i].name || layout[i].shape != ckpt.layout[i].shape)
        detail = " (first difference at entry " + std::to_string(i) + ": expected " + layout[i].name + " " +
                 layout[i].shape.ToString() + ", got " + ckpt.layout[i].name + " " + ckpt.layout[i].shape.ToString() + ")";
    if (detail.empty() && layout.size() != ckpt.layout.size()) {  // one is the other plus entries at its end
      const bool more = layout.size() > ckpt.layout.size();
      const nn::ParamEntry& e = more ? layout[ckpt.layout.size()] : ckpt.layout[layout.size()];
      detail = std::string(" (") + (more ? "this config has " : "the checkpoint has ") + e.name +
               " and the other does not, e.g. setter.support_weight on in one of them)";
    }
    return InvalidArgument("setter checkpoint layout mismatch: expected hash " + Hex(hash) + ", got " +
                           Hex(ckpt.layout_hash) + detail);
  }
  size_t floats = 0;
  for (const nn::ParamStore* s : Stores()) floats += static_cast<size_t>(s->num_floats());
  if (ckpt.params.size() != floats)
    return InvalidArgument("setter checkpoint has " + std::to_string(ckpt.params.size()) + " parameters, expected " +
                           std::to_string(floats));
  if (ckpt.optimizer_kind != "adam")
    return InvalidArgument("setter checkpoint optimizer '" + ckpt.optimizer_kind + "' != 'adam'");
  size_t slots = 0;
  for (const Group& g : groups_) slots += 2 * static_cast<size_t>(g.store->num_floats());
  if (ckpt.optimizer_slots.size() != slots)
    return InvalidArgument("setter checkpoint optimizer state has " + std::to_string(ckpt.optimizer_slots.size()) +
                           " floats, expected " + std::to_string(slots));
  const auto steps = ckpt.counters.find("setter_steps");
  if (steps == ckpt.counters.end()) return DataLoss("checkpoint has no 'setter_steps' counter (not a setter checkpoint)");
  for (const Group& g : groups_)
    if (!ckpt.counters.contains("adam_steps/" + g.name))
      return DataLoss("setter checkpoint has no 'adam_steps/" + g.name + "' counter");
  if (!ckpt.rng) return DataLoss("setter checkpoint has no RNG state");
  // A checkpoint from before the constants were recorded says only "setter".
  if (const std::string mine = ConstantsMetadata(); ckpt.metadata != "setter" && ckpt.metadata != mine) {
    if (const auto d = FirstDifferentWord(ckpt.metadata, mine))
      return InvalidArgument("setter checkpoint was written with " + std::string(d->first) + ", this config has " +
                             std::string(d->second));
    return InvalidArgument("setter checkpoint metadata '" + ckpt.metadata + "' != '" + mine + "'");
  }
  // Everything checked: the loads below cannot fail halfway.
  size_t offset = 0;
  for (nn::ParamStore* s : Stores()) {
    const size_t k = static_cast<size_t>(s->num_floats());
    SSC_RETURN_IF_ERROR(s->LoadSnapshot(std::span<const float>(ckpt.params).subspan(offset, k), s->layout_hash()));
    offset += k;
  }
  offset = 0;
  for (const Group& g : groups_) {
    const size_t k = 2 * static_cast<size_t>(g.store->num_floats());
    SSC_RETURN_IF_ERROR(g.adam->LoadState(ckpt.counters.at("adam_steps/" + g.name),
                                          std::span<const float>(ckpt.optimizer_slots).subspan(offset, k)));
    offset += k;
  }
  steps_ = steps->second;
  rng_.SetState(*ckpt.rng);
  return Status::Ok();
}

}  // namespace ssc::setter
