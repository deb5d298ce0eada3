#include "setter_learner/terms/support.h"

#include <algorithm>
#include <limits>

namespace ssc::setter {

namespace {

const ConfigTable<SupportOptions>& SupportKeys() {
  using O = SupportOptions;
  static const ConfigTable<O> table =
      ConfigTable<O>("the setter's support barrier (setter_learner/terms/support.cc)")
          .Field("setter.support_weight", &O::weight, InRange("[0,inf)"),
                 "weight of a barrier mean relu(d^2 / r^2 - 1) on the setter's samples, d the distance to the nearest of "
                 "the last setter.support_memory achieved goals (coordinates in units of the goal box's range), r = "
                 "setter.support_radius: feasibility then meets a low f inside the region the solver has been where it "
                 "can (0: off; conditioned setters choose the nearest goal among those of episodes with similar "
                 "conditioning features)")
          .Field("setter.support_radius", &O::radius, InRange("(0,1]"),
                 "setter.support_weight > 0: radius of the region around each remembered achieved goal, in units of the "
                 "goal box's range")
          .Field("setter.support_memory", &O::memory, InRange("[1,65536]"),
                 "setter.support_weight > 0: achieved goals remembered (the newest, from the setter learner's batches); "
                 "each setter step searches them all for every sample, goal and conditioning features (4096: ~1.1 ms on "
                 "bench_setter's 4.5 ms step for location finding, unconditioned)");
  return table;
}

class Support final : public SetterTerm {
 public:
  Support(const SupportOptions& options, TermSetup& setup)
      : options_(options),
        state_(setup.state),
        d_(setup.net.goal_dim()),
        features_(setup.net.feature_dim()),
        memory_(setup.state.Add("trainer/support_memory", {options.memory, d_ + features_}, nn::Init::Zeros())),
        fill_(setup.state.Add("trainer/support_fill", {2}, nn::Init::Zeros())) {
    for (int k = 0; k < d_; ++k) {
      low_.push_back(setup.net.flow.low[static_cast<size_t>(k)]);
      inv_range_.push_back(1.f / (setup.net.flow.high[static_cast<size_t>(k)] - low_.back()));
    }
  }

  nn::Tensor Loss(const TermContext& ctx, NamedScalars& stats) override {
    const int d = d_, F = features_, w = d + F;
    const int64_t cap = options_.memory;
    float* memory = state_.value(memory_);  // [cap, d + F]: goal in units of the range, then features
    float* fill = state_.value(fill_);      // {held, next}: integers <= 65536, exact in float
    int64_t held = static_cast<int64_t>(fill[0]), next = static_cast<int64_t>(fill[1]);
    const SetterBatch& b = ctx.batch;
    const float* feat = F > 0 ? ctx.features.data() : nullptr;  // values only: no gradient through the memory
    for (size_t r = 0; r < b.achieved_rows.size(); ++r) {
      float* slot = memory + next * w;
      for (int k = 0; k < d; ++k)
        slot[k] = (b.achieved[r * static_cast<size_t>(d) + static_cast<size_t>(k)] - low_[static_cast<size_t>(k)]) *
                  inv_range_[static_cast<size_t>(k)];
      if (F > 0) std::copy_n(feat + static_cast<int64_t>(b.achieved_rows[r]) * F, F, slot + d);
      next = (next + 1) % cap;
      held = std::min(held + 1, cap);
    }
    fill[0] = static_cast<float>(held);
    fill[1] = static_cast<float>(next);
    if (held == 0) return {};
    nn::Graph& g = ctx.graph;
    const int64_t n = ctx.n();
    const nn::Tensor u = (ctx.goals - g.Constant({1, d}, low_)) * g.Constant({1, d}, inv_range_);
    // The nearest remembered goal of each sample (no gradient through the choice).
    nearest_.resize(static_cast<size_t>(n * d));
    const float* ud = u.data();
    const float* gen_feat = F > 0 ? ctx.gen_features.data() : nullptr;
    const float inv_f = F > 0 ? 1.f / static_cast<float>(F) : 0.f;
    for (int64_t i = 0; i < n; ++i) {
      float best = std::numeric_limits<float>::infinity();
      int64_t arg = 0;
      for (int64_t j = 0; j < held; ++j) {
        const float* m = memory + j * w;
        float dist = 0.f;
        for (int k = 0; k < d; ++k) {
          const float diff = ud[i * d + k] - m[k];
          dist += diff * diff;
        }
        if (F > 0) {
          float cd = 0.f;
          for (int k = 0; k < F; ++k) {
            const float diff = gen_feat[i * F + k] - m[d + k];
            cd += diff * diff;
          }
          dist += cd * inv_f;
        }
        if (dist < best) best = dist, arg = j;
      }
      std::copy_n(memory + arg * w, d, nearest_.begin() + i * d);
    }
    const float r2 = options_.radius * options_.radius;
    const nn::Tensor q = nn::SumLast(nn::Square(u - g.Constant({n, d}, nearest_)));
    int64_t outside = 0;
    for (int64_t i = 0; i < n; ++i) outside += q.data()[i] > r2;
    stats.Add("support_outside", static_cast<double>(outside) / static_cast<double>(n));
    return nn::Mean(nn::Relu(q * (1.f / r2) - 1.f));
  }

 private:
  SupportOptions options_;
  nn::ParamStore& state_;
  int d_, features_;
  int memory_, fill_;  // indices in the state store
  std::vector<float> low_, inv_range_, nearest_;
};

const SetterTermRegistrar<SupportOptions, Support> kRegistrar(SupportKeys(), [](SupportOptions& o) {
  o.on = o.weight > 0.f;
});

}  // namespace
}  // namespace ssc::setter
