#include "setter_learner/terms/entropy_floor.h"


namespace ssc::setter {

namespace {

const ConfigTable<EntropyFloorOptions>& EntropyFloorKeys() {
  using O = EntropyFloorOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's entropy floor (setter_learner/terms/entropy_floor.cc)")
          .Field("setter.entropy_floor_weight", &O::weight, InRange("[0,inf)"),
                 "weight of the penalty max(0, H_min - H)^2 on the setter's entropy estimate H (0: off)")
          .Field("setter.entropy_floor_gap", &O::gap, InRange("[0,inf)"),
                 "H_min = entropy of the uniform distribution on the goal box minus this many nats");
  return table;
}

class EntropyFloor final : public SetterTerm {
 public:
  EntropyFloor(const EntropyFloorOptions& options, TermSetup&) : options_(options) {}
  nn::Tensor Loss(const TermContext& ctx, NamedScalars&) override {
    // H_min - H = H_min + mean log p.
    const float h_min = static_cast<float>(ctx.uniform_entropy) - options_.gap;
    return nn::Square(nn::Relu(ctx.mean_log_prob + h_min));
  }

 private:
  EntropyFloorOptions options_;
};

const SetterTermRegistrar<EntropyFloorOptions, EntropyFloor> kRegistrar(EntropyFloorKeys(), [](EntropyFloorOptions& o) {
  o.on = o.weight > 0.f;
});

}  // namespace
}  // namespace ssc::setter
