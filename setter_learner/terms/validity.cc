#include "setter_learner/terms/validity.h"

namespace ssc::setter {

namespace {

const ConfigTable<ValidityOptions>& ValidityKeys() {
  using O = ValidityOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's validity loss (setter_learner/terms/validity.cc)")
          .Field("setter.loss_validity", &O::on, "validity loss -log p(achieved goal + xi | f) on")
          .Field("setter.validity_weight", &O::weight, InRange("[0,inf)"), "weight of the validity loss in the setter loss")
          .Field("setter.validity_noise", &O::noise, InRange("[0,1)"),
                 "validity noise xi ~ U(0, delta) per goal coordinate, delta as a fraction of that coordinate's range");
  return table;
}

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

const SetterTermRegistrar<ValidityOptions, Validity> kRegistrar(ValidityKeys());

}  // namespace
}  // namespace ssc::setter
