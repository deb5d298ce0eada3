#include "setter_learner/terms/entropy_floor.h"

#include <cmath>

namespace ssc::setter {

Result<EntropyFloorOptions> EntropyFloorOptions::FromConfig(const Config& config) {
  EntropyFloorOptions o;
  SSC_ASSIGN_OR_RETURN(o.weight, NonNegativeFloat(config, "setter.entropy_floor_weight"));
  o.on = o.weight > 0.f;
  o.gap = static_cast<float>(config.Float("setter.entropy_floor_gap"));
  SSC_RETURN_IF_ERROR(o.Validate());
  return o;
}

Status EntropyFloorOptions::Validate() const {
  SSC_RETURN_IF_ERROR(TermOptions::Validate());
  if (!std::isfinite(gap)) return InvalidArgument("setter.entropy_floor_gap must be finite");
  return Status::Ok();
}

namespace {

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

const SetterTermRegistrar<EntropyFloorOptions, EntropyFloor> kRegistrar;

}  // namespace
}  // namespace ssc::setter
