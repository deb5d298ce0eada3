// Goal source "uniform": uniform over [low, high] of every goal dimension (the paper's
// "random goals" baseline, section 4).
#include "actor/goal_source.h"

#include "common/base/check.h"

namespace ssc::actor {
namespace {

class UniformGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override {
    const env::GoalSpace& space = ctx.env.spec().goal;
    SSC_CHECK_EQ(static_cast<int>(goal.size()), space.dim);
    for (int i = 0; i < space.dim; ++i) goal[i] = static_cast<float>(rng.Uniform(space.low[i], space.high[i]));
  }
  dds::GoalSource kind() const override { return dds::kGoalUniform; }
};

const GoalSourceRegistrar kUniform({
    /*kind=*/dds::kGoalUniform,
    /*doc=*/"uniform over the goal box",
    /*factory=*/[](env::Env&, const GoalSourceDeps&) -> Result<std::unique_ptr<GoalSource>> {
      return std::unique_ptr<GoalSource>(new UniformGoalSource());
    }});

}  // namespace
}  // namespace ssc::actor
