// Goal source "desired": the env's desired distribution of this episode (paper section 4.3,
// the "desired only" baseline).
#include "actor/goal_source.h"

namespace ssc::actor {
namespace {

class DesiredGoalSource final : public GoalSource {
 public:
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override {
    ctx.env.SampleDesiredGoal(rng, goal);
  }
  dds::GoalSource kind() const override { return dds::kGoalDesired; }
};

const GoalSourceRegistrar kDesired({
    /*kind=*/dds::kGoalDesired,
    /*doc=*/"the env's desired goal distribution",
    /*factory=*/[](env::Env&, const GoalSourceDeps&) -> Result<std::unique_ptr<GoalSource>> {
      return std::unique_ptr<GoalSource>(new DesiredGoalSource());
    }});

}  // namespace
}  // namespace ssc::actor
