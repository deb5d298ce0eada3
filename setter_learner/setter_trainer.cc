#include "setter_learner/setter_trainer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

#include "common/base/check.h"
#include "common/base/words.h"
#include "setter_learner/setter_metrics.h"
#include "setter_learner/terms/desirability.h"

namespace ssc::setter {

using nn::Graph;
using nn::Tensor;

namespace {

bool AllFinite(std::span<const float> v) {
  return std::all_of(v.begin(), v.end(), [](float x) { return std::isfinite(x); });
}

std::string Hex(uint64_t v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace

Result<SetterOptions> SetterOptions::FromConfig(const Config& cfg) {
  SSC_ASSIGN_OR_RETURN(SetterOptions o, SetterKeys().Read(cfg));
  for (const std::string& name : SetterTermNames()) {
    SSC_ASSIGN_OR_RETURN(std::unique_ptr<TermOptions> t, FindSetterTerm(name)->from_config(cfg));
    o.terms.Set(name, std::move(t));
  }
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status SetterOptions::Validate() const {
  SSC_RETURN_IF_ERROR(SetterKeys().Check(*this));
  for (const auto& [name, t] : terms.all()) SSC_RETURN_IF_ERROR(FindSetterTerm(name)->check(*t));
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
  const DesirabilityOptions& des = options_.term<DesirabilityOptions>();
  shape_.goal_dim = net.goal_dim();
  if (net.conditioning == models::SetterConditioningKind::kResize4) shape_.conditioning_size = net.conditioning_size;
  if (net.conditioning == models::SetterConditioningKind::kResnet) shape_.observation_size = net.observation_size();
  shape_.desired = des.on;
  if (des.on) {
    models::CriticConfig cc;
    cc.goal_dim = net.goal_dim();
    cc.hidden = des.critic_hidden;
    cc.clip = des.critic_clip;
    critic_ = std::make_unique<models::WassersteinCritic>(cc, critic_store_, "critic");
  }
  TermSetup setup{net_config_, state_store_};
  for (const auto& [name, o] : options_.terms.all())
    if (o->on) terms_.push_back({name, o->weight, FindSetterTerm(name)->make(*o, setup)});
  cond_store_.Initialize(DeriveSeed(seed, 1));
  flow_store_.Initialize(DeriveSeed(seed, 2));
  judge_store_.Initialize(DeriveSeed(seed, 3));
  critic_store_.Initialize(DeriveSeed(seed, 4));
  state_store_.Initialize(0);
  if (critic_) critic_->ClipParameters();
  judge_opt_ = std::make_unique<nn::Adam>(judge_store_, options.adam);
  groups_.push_back({"judge", &judge_store_, judge_opt_.get()});
  setter_opt_ = std::make_unique<nn::Adam>(flow_store_, options.adam);
  groups_.push_back({"setter", &flow_store_, setter_opt_.get()});
  if (cond_store_.size() > 0) {
    cond_opt_ = std::make_unique<nn::Adam>(cond_store_, options.adam);
    groups_.push_back({"conditioning", &cond_store_, cond_opt_.get()});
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

Result<std::unique_ptr<SetterTrainer>> SetterTrainer::Create(const Config& config, const models::SetterEnvSpec& spec,
                                                             uint64_t seed) {
  SSC_ASSIGN_OR_RETURN(models::SetterNetConfig net, models::SetterNetConfig::FromConfig(config, spec));
  SSC_ASSIGN_OR_RETURN(models::JudgeConfig judge, models::JudgeConfig::FromConfig(config, net.goal_dim(), net.feature_dim()));
  SSC_ASSIGN_OR_RETURN(SetterOptions options, SetterOptions::FromConfig(config));
  return std::make_unique<SetterTrainer>(net, judge, options, seed);
}

std::vector<std::string> SetterTrainer::term_names() const {
  std::vector<std::string> names;
  for (const EnabledTerm& t : terms_) names.push_back(t.name);
  return names;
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
  if (options_.term<DesirabilityOptions>().on && (e.desired_goal.size() != d || !AllFinite(e.desired_goal)))
    return InvalidArgument("desirability is on but the setter example's desired goal has " +
                           std::to_string(e.desired_goal.size()) + " values (or a non-finite one), expected " +
                           std::to_string(d) + " finite");
  return Status::Ok();
}

void SetterTrainer::GatherConditioning(std::span<const SetterExample> rows, int64_t n) {
  cond_floats_.clear();
  cond_obs_.clear();
  if (net_config_.feature_dim() == 0) return;
  SSC_CHECK_EQ(static_cast<int64_t>(rows.size()), n);
  for (const SetterExample& e : rows) {
    if (net_config_.conditioning == models::SetterConditioningKind::kResize4) {
      SSC_CHECK_EQ(static_cast<int>(e.conditioning.size()), net_config_.conditioning_size);
      cond_floats_.insert(cond_floats_.end(), e.conditioning.begin(), e.conditioning.end());
    } else {
      SSC_CHECK_EQ(static_cast<int64_t>(e.first_observation.size()), net_config_.observation_size());
      cond_obs_.insert(cond_obs_.end(), e.first_observation.begin(), e.first_observation.end());
    }
  }
}

Tensor SetterTrainer::Features(int64_t n, std::span<const float> floats, std::span<const uint8_t> obs) {
  return features_.Compute(graph_, n, floats, obs);
}

void SetterTrainer::BeginConditioning() { cond_store_.ZeroGrad(); }

void SetterTrainer::StepConditioning() {
  if (cond_opt_) cond_opt_->Step(cond_store_);
}

NamedScalars SetterTrainer::JudgeUpdate(const SetterBatch& b) {
  SSC_CHECK_GT(b.n, 0);
  const int64_t n = b.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  judge_store_.ZeroGrad();
  const Tensor logits = judge_.Logit(graph_, graph_.Constant({n, d}, b.goals), Features(b));
  const Tensor loss = nn::Mean(nn::SigmoidCrossEntropyWithLogits(logits, graph_.Constant({n, 1}, b.labels)));
  NamedScalars st;
  st.Add("judge.loss", loss.item());
  const std::span<const float> lv(logits.data(), static_cast<size_t>(n));
  int correct = 0;
  double sum_logit = 0, sum_label = 0;
  for (size_t i = 0; i < lv.size(); ++i) {
    correct += (lv[i] > 0.f) == (b.labels[i] > 0.5f);
    sum_logit += lv[i];
    sum_label += b.labels[i];
  }
  st.Add("judge.accuracy", static_cast<double>(correct) / static_cast<double>(n));
  if (const auto auc = BinaryAuc(lv, b.labels)) st.Add("judge.auc", *auc);
  st.Add("judge.mean_logit", sum_logit / static_cast<double>(n));
  st.Add("judge.success_rate", sum_label / static_cast<double>(n));
  graph_.Backward(loss);
  judge_opt_->Step(judge_store_);
  return st;
}

NamedScalars SetterTrainer::TrainJudge(const SetterBatch& batch) {
  BeginConditioning();
  NamedScalars st = JudgeUpdate(batch);
  StepConditioning();
  return st;
}

NamedScalars SetterTrainer::TrainJudge(std::span<const SetterExample> batch) {
  PackBatch(batch, shape_, packed_);
  return TrainJudge(packed_);
}

float SetterTrainer::TrainCritic(const SetterBatch& b) {
  SSC_CHECK_MSG(critic_ != nullptr, "TrainCritic with setter.loss_desirability off");
  const int64_t n = b.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  critic_store_.ZeroGrad();
  Tensor setter_goals;
  {
    nn::NoGradGuard no_grad(graph_);
    std::vector<float> z(static_cast<size_t>(n * d)), f(static_cast<size_t>(n));
    for (float& v : z) v = static_cast<float>(rng_.Normal());
    for (float& v : f) v = models::SampleFeasibility(rng_);
    setter_goals = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, f), Features(b)).value;
  }
  // Paper section 3.3: L_disc = E_desired[D(g)] - E_setter[D(S(z,f))]. Minimising it makes D
  // low on desired goals and high on the setter's, so the setter's beta * E[D(S)] pulls it
  // toward the desired distribution; -L_disc estimates the Wasserstein distance.
  const Tensor loss = nn::Mean(critic_->Score(graph_, graph_.Constant({n, d}, b.desired))) -
                      nn::Mean(critic_->Score(graph_, setter_goals));
  const float wasserstein = -loss.item();
  graph_.Backward(loss);
  critic_opt_->Step(critic_store_);
  critic_->ClipParameters();  // before the setter step (appendix A)
  return wasserstein;
}

float SetterTrainer::TrainCritic(std::span<const SetterExample> batch) {
  PackBatch(batch, shape_, packed_);
  return TrainCritic(packed_);
}

NamedScalars SetterTrainer::SetterUpdate(const SetterBatch& b) {
  SSC_CHECK_GT(b.n, 0);
  const int64_t n = b.n;
  const int d = net_config_.goal_dim();
  graph_.Reset();
  flow_store_.ZeroGrad();
  NamedScalars st;
  TermContext ctx(graph_, rng_, b, net_config_, flow_, judge_, critic_.get(), uniform_entropy_, Features(b));
  int64_t group = 1;
  for (EnabledTerm& t : terms_) group = std::max(group, t.term->Prepare(ctx, st));
  group = std::min(group, n);
  // Rows [k G, (k + 1) G) share f and the episode of row k G; the last n mod G keep their own.
  const int64_t grouped = n / group * group;
  ctx.group = group;
  ctx.leader.resize(static_cast<size_t>(n));
  for (int64_t i = 0; i < n; ++i) ctx.leader[static_cast<size_t>(i)] = static_cast<int>(i < grouped ? i / group * group : i);
  std::vector<float> z(static_cast<size_t>(n * d));
  ctx.f.resize(static_cast<size_t>(n));
  ctx.logit_f.resize(static_cast<size_t>(n));
  for (float& v : z) v = static_cast<float>(rng_.Normal());
  for (size_t i = 0; i < ctx.f.size(); ++i) {
    const size_t l = static_cast<size_t>(ctx.leader[i]);
    ctx.f[i] = l == i ? models::SampleFeasibility(rng_) : ctx.f[l];
    ctx.logit_f[i] = Logit(ctx.f[i]);
  }
  ctx.gen_features = group > 1 && ctx.features.valid() ? SelectRows(ctx.features, ctx.leader) : ctx.features;
  const auto gen = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, ctx.f), ctx.gen_features);
  ctx.goals = gen.value;
  ctx.log_prob = gen.log_prob;
  ctx.mean_log_prob = nn::Mean(gen.log_prob);
  st.Add("setter_entropy", -ctx.mean_log_prob.item());
  Tensor total;
  for (EnabledTerm& t : terms_) {
    const Tensor loss = t.term->Loss(ctx, st);
    if (!loss.valid()) continue;
    st.Add("setter_loss." + t.name, loss.item());
    const Tensor term = loss * t.weight;
    total = total.valid() ? total + term : term;
  }
  if (!total.valid()) return st;  // nothing to optimise this step (e.g. validity only, no sample)
  st.Add("setter_loss.total", total.item());
  graph_.Backward(total);
  setter_opt_->Step(flow_store_);
  return st;
}

NamedScalars SetterTrainer::TrainSetter(const SetterBatch& batch) {
  BeginConditioning();
  NamedScalars st = SetterUpdate(batch);
  StepConditioning();
  return st;
}

NamedScalars SetterTrainer::TrainSetter(std::span<const SetterExample> batch) {
  PackBatch(batch, shape_, packed_);
  return TrainSetter(packed_);
}

StepStats SetterTrainer::Step(const SetterBatch& batch) {
  StepStats st;
  BeginConditioning();
  st.scalars = JudgeUpdate(batch);
  if (critic_) st.scalars.Add("wasserstein", TrainCritic(batch));
  st.scalars.Append(SetterUpdate(batch));
  StepConditioning();
  st.step = ++steps_;
  return st;
}

StepStats SetterTrainer::Step(std::span<const SetterExample> batch) {
  PackBatch(batch, shape_, packed_);
  return Step(packed_);
}

std::vector<float> SetterTrainer::Generate(std::span<const float> z, std::span<const float> f,
                                           std::span<const SetterExample> conditioning, std::vector<float>* log_prob) {
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(f.size());
  SSC_CHECK_EQ(static_cast<int64_t>(z.size()), n * d);
  GatherConditioning(conditioning, n);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const auto out = flow_.Generate(graph_, graph_.Constant({n, d}, z), graph_.Constant({n, 1}, f), Features(n, cond_floats_, cond_obs_));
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
  const auto out = flow_.Invert(graph_, graph_.Constant({n, d}, goals), graph_.Constant({n, 1}, f), Features(n, cond_floats_, cond_obs_));
  return std::vector<float>(out.log_prob.data(), out.log_prob.data() + n);
}

std::vector<float> SetterTrainer::JudgeLogits(std::span<const float> goals, std::span<const SetterExample> conditioning) {
  const int d = net_config_.goal_dim();
  const int64_t n = static_cast<int64_t>(goals.size()) / d;
  SSC_CHECK_EQ(static_cast<int64_t>(goals.size()), n * d);
  GatherConditioning(conditioning, n);
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const Tensor out = judge_.Logit(graph_, graph_.Constant({n, d}, goals), Features(n, cond_floats_, cond_obs_));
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
    const Tensor one = Features(1, cond_floats_, cond_obs_);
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
  // Checkpoints of the earlier layout: two Adam optimizers over the shared ResNet, or the
  // running loss magnitudes of the removed loss normalisation. Their optimizer state has no
  // place here, so they are refused by name rather than by a hash.
  if (ckpt.counters.contains("adam_steps/judge_conditioning") || ckpt.counters.contains("adam_steps/setter_conditioning"))
    return InvalidArgument(
        "setter checkpoint has two optimizers for the conditioning ResNet (judge_conditioning, setter_conditioning); "
        "this setter learner steps it with one (conditioning), so the checkpoint cannot be restored: start a new run");
  for (const nn::ParamEntry& e : ckpt.layout)
    if (e.name == "trainer/loss_magnitude")
      return InvalidArgument("setter checkpoint holds trainer/loss_magnitude (setter.loss_normalization, since removed); "
                             "it cannot be restored: start a new run");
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
