#include "setter_learner/terms/feasibility.h"

#include <algorithm>

namespace ssc::setter {

namespace {
Result<FeasibilityForm> ParseForm(const std::string& s) {
  if (s == "goal") return FeasibilityForm::kGoal;
  if (s == "blend") return FeasibilityForm::kBlend;
  return InvalidArgument("setter.feasibility_form '" + s + "' is not one of goal, blend");
}
}  // namespace

Result<FeasibilityOptions> FeasibilityOptions::FromConfig(const Config& config) {
  FeasibilityOptions o;
  o.on = config.Bool("setter.loss_feasibility");
  SSC_ASSIGN_OR_RETURN(o.weight, NonNegativeFloat(config, "setter.feasibility_weight"));
  SSC_ASSIGN_OR_RETURN(o.form, ParseForm(config.Str("setter.feasibility_form")));
  o.group = static_cast<int>(config.Int("setter.feasibility_group"));
  o.blend_from = static_cast<float>(config.Float("setter.feasibility_blend_from"));
  o.blend_to = static_cast<float>(config.Float("setter.feasibility_blend_to"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status FeasibilityOptions::Validate() const {
  SSC_RETURN_IF_ERROR(TermOptions::Validate());
  if (group < 1) return InvalidArgument("setter.feasibility_group must be >= 1, got " + std::to_string(group));
  if (!(blend_from >= 0.f && blend_from < blend_to && blend_to <= 1.f))
    return InvalidArgument("setter.feasibility_blend_from and _to must satisfy 0 <= from < to <= 1, got " +
                           std::to_string(blend_from) + " and " + std::to_string(blend_to));
  return Status::Ok();
}

namespace {

// log sum_j exp x[k, j] for x [K, M] -> [K, 1], stable: x - log_softmax(x) is that value in
// every column.
nn::Tensor LogSumExpLast(nn::Tensor x) { return nn::Slice(x - nn::LogSoftmax(x), -1, 0, 1); }

class Feasibility final : public SetterTerm {
 public:
  Feasibility(const FeasibilityOptions& options, TermSetup& setup)
      : options_(options), state_(setup.state), blend_(setup.state.Add("trainer/feasibility_blend", {1}, nn::Init::Zeros())) {}

  int64_t Prepare(const TermContext& ctx, NamedScalars& stats) override {
    a_ = 0.f;
    if (options_.form != FeasibilityForm::kBlend) return 1;
    float& blend = state_.value(blend_)[0];
    const SetterBatch& b = ctx.batch;
    if (!b.achieved_rows.empty()) {
      nn::NoGradGuard no_grad(ctx.graph);
      const int64_t m = static_cast<int64_t>(b.achieved_rows.size());
      const nn::Tensor fe = ctx.features.valid() ? SelectRows(ctx.features, b.achieved_rows) : nn::Tensor();
      const float mastery =
          nn::Mean(nn::Sigmoid(ctx.judge.Logit(ctx.graph, ctx.graph.Constant({m, ctx.goal_dim()}, b.achieved), fe))).item();
      stats.Add("achieved_feasibility", mastery);
      blend = std::clamp((mastery - options_.blend_from) / (options_.blend_to - options_.blend_from), 0.f, 1.f);
    }
    a_ = blend;
    stats.Add("feasibility_blend", a_);
    return a_ > 0.f ? options_.group : 1;
  }

  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override {
    nn::Graph& g = ctx.graph;
    const int64_t n = ctx.n(), group = ctx.group;
    const nn::Tensor j = ctx.judge.Logit(g, ctx.goals, ctx.gen_features);
    const auto goal_loss = [&] { return nn::Mean(nn::Square(j - g.Constant({n, 1}, ctx.logit_f))); };
    if (a_ == 0.f || group == 1) return goal_loss();
    // logit of the group's mean success m = log m - log(1 - m), each term a log-mean-exp of
    // log sigmoid(+-J): finite however saturated the judge is.
    const int64_t groups = n / group, grouped = groups * group;
    const nn::Tensor jg = nn::Reshape(nn::Slice(j, 0, 0, grouped), {groups, group});
    const nn::Tensor logit_mean = LogSumExpLast(nn::LogSigmoid(jg)) - LogSumExpLast(nn::LogSigmoid(nn::Neg(jg)));
    target_.resize(static_cast<size_t>(groups));
    for (int64_t k = 0; k < groups; ++k) target_[static_cast<size_t>(k)] = ctx.logit_f[static_cast<size_t>(k * group)];
    const nn::Tensor group_loss = nn::Mean(nn::Square(logit_mean - g.Constant({groups, 1}, target_)));
    return a_ < 1.f ? goal_loss() * (1.f - a_) + group_loss * a_ : group_loss;
  }

 private:
  FeasibilityOptions options_;
  nn::ParamStore& state_;
  int blend_;       // index in the state store: the blend's last a
  float a_ = 0.f;  // this step's weight of the group form
  std::vector<float> target_;
};

const SetterTermRegistrar<FeasibilityOptions, Feasibility> kRegistrar;

}  // namespace
}  // namespace ssc::setter
