#include "setter_learner/terms/validity.h"

namespace ssc::setter {

Result<ValidityOptions> ValidityOptions::FromConfig(const Config& config) {
  ValidityOptions o;
  o.on = config.Bool("setter.loss_validity");
  SSC_ASSIGN_OR_RETURN(o.weight, NonNegativeFloat(config, "setter.validity_weight"));
  SSC_ASSIGN_OR_RETURN(o.noise, NonNegativeFloat(config, "setter.validity_noise"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status ValidityOptions::Validate() const {
  SSC_RETURN_IF_ERROR(TermOptions::Validate());
  if (!(noise >= 0.f && noise < 1.f)) return InvalidArgument("setter.validity_noise must be in [0, 1)");
  return Status::Ok();
}

namespace {

class Validity final : public SetterTerm {
 public:
  Validity(const ValidityOptions& options, TermSetup&) : options_(options) {}

  nn::Tensor Loss(const TermContext& ctx, NamedScalars& stats) override {
    const SetterBatch& b = ctx.batch;
    const int64_t m = static_cast<int64_t>(b.achieved_rows.size());
    if (m == 0) return {};
    const int d = ctx.goal_dim();
    const auto& low = ctx.net.flow.low;
    const auto& high = ctx.net.flow.high;
    noisy_.assign(b.achieved.begin(), b.achieved.end());
    for (size_t i = 0; i < noisy_.size(); ++i) {
      const size_t k = i % static_cast<size_t>(d);
      noisy_[i] += static_cast<float>(ctx.rng.Uniform(0.0, static_cast<double>(options_.noise * (high[k] - low[k]))));
    }
    f_.resize(static_cast<size_t>(m));
    for (float& v : f_) v = models::SampleFeasibility(ctx.rng);
    const nn::Tensor fe = ctx.features.valid() ? SelectRows(ctx.features, b.achieved_rows) : nn::Tensor();
    const auto inv = ctx.flow.Invert(ctx.graph, ctx.graph.Constant({m, d}, noisy_), ctx.graph.Constant({m, 1}, f_), fe);
    stats.Add("validity_samples", static_cast<double>(m));
    return -nn::Mean(inv.log_prob);
  }

 private:
  ValidityOptions options_;
  std::vector<float> noisy_, f_;
};

const SetterTermRegistrar<ValidityOptions, Validity> kRegistrar;

}  // namespace
}  // namespace ssc::setter
