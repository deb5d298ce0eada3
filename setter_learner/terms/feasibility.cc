#include "setter_learner/terms/feasibility.h"

#include <algorithm>

namespace ssc::setter {

Status FeasibilityOptions::Validate() const {
  if (!(blend_from < blend_to))
    return InvalidArgument("setter.feasibility_blend_from and _to must satisfy from < to, got " +
                           std::to_string(blend_from) + " and " + std::to_string(blend_to));
  return Status::Ok();
}

namespace {

const ConfigTable<FeasibilityOptions>& FeasibilityKeys() {
  using O = FeasibilityOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's feasibility loss (setter_learner/terms/feasibility.cc)")
          .Field("setter.loss_feasibility", &O::on, "feasibility loss (J(S(z,f)) - logit f)^2 on")
          .Field("setter.feasibility_weight", &O::weight, InRange("[0,inf)"),
                 "weight of the feasibility loss in the setter loss")
          .Enum("setter.feasibility_form", &O::form, {{"goal", FeasibilityForm::kGoal}, {"blend", FeasibilityForm::kBlend}},
                "goal (paper): each goal's (J(S(z,f)) - logit f)^2 | blend: (1 - a) goal + a group, group = (logit(mean "
                "sigmoid J) - logit f)^2 over setter.feasibility_group goals that share f and the episode (a mixture of "
                "easy and hard goals can be feasible on average), a ramping from 0 to 1 as the judge's mean success on the "
                "batch's achieved goals goes from setter.feasibility_blend_from to _to")
          .Field("setter.feasibility_group", &O::group, InRange("[1,65536]"),
                 "goals per shared f (and episode) in setter.feasibility_form=blend")
          .Field("setter.feasibility_blend_from", &O::blend_from, InRange("[0,1]"),
                 "feasibility_form=blend: the judge's mean success on achieved goals below which the loss is the goal form")
          .Field("setter.feasibility_blend_to", &O::blend_to, InRange("[0,1]"),
                 "feasibility_form=blend: ... above which it is the group form (linear in between)");
  return table;
}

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

const SetterTermRegistrar<FeasibilityOptions, Feasibility> kRegistrar(FeasibilityKeys());

}  // namespace
}  // namespace ssc::setter
