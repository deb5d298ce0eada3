// Goal source "oracle": the env's valid goals (SampleValidGoal), the paper's oracle baseline. An
// env that cannot know its valid goals is refused when the source is made, so Sample never
// silently falls back to another distribution.
//
// For ablations of what a setter's unreachable goals cost the solver, the oracle can replace a
// share of its goals by goals no expert reaches (actor.oracle_invalid_share): either anywhere in
// the invalid part of the goal box, or within a distance of the valid region (a valid goal
// displaced by a uniform offset in [-near, near] per coordinate, actor.oracle_invalid_near):
// what a calibrated setter's low-f goals look like once the solver reaches the whole room.
//
// A share of the episodes can instead get a goal uniform over the goal box
// (actor.oracle_uniform_share), drawn before any of the above: oracle goals with the random-goals
// baseline mixed in. Where the eval distribution is uniform (the 3D room's colour tasks) its
// reachable part is then trained on, which the oracle alone never asks for.
#include <algorithm>
#include <optional>
#include <vector>

#include "actor/goal_source.h"
#include "actor/oracle_goal_source.h"
#include "common/base/check.h"

namespace ssc::actor {
namespace {

// FailedPrecondition if `env` has no oracle, or cannot tell invalid goals when `mix` asks for
// them.
Status CheckSupported(const env::Env& env, const OracleInvalidMix& mix) {
  // Probe on a copy of a fixed stream: the actor's own rng is not consumed.
  Rng probe(0);
  std::vector<float> goal(static_cast<size_t>(env.spec().goal.dim));
  if (!env.SampleValidGoal(probe, goal)) {
    return FailedPrecondition("env '" + env.spec().name +
                              "' has no oracle goals (SampleValidGoal is unsupported); use actor.goal_source=uniform");
  }
  if (mix.share > 0.0 && !env.IsValidGoal(goal).has_value()) {
    return FailedPrecondition("actor.oracle_invalid_share > 0 needs an env that can tell invalid goals; env '" +
                              env.spec().name + "' cannot");
  }
  return Status::Ok();
}

class OracleGoalSource final : public GoalSource {
 public:
  explicit OracleGoalSource(OracleInvalidMix mix) : mix_(mix) {}
  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override;
  dds::GoalSource kind() const override { return dds::kGoalOracle; }
  std::string Report(JsonObject& metrics) override;

 private:
  OracleInvalidMix mix_;
  int64_t invalid_drawn_ = 0, invalid_exhausted_ = 0, uniform_drawn_ = 0;  // since the last report
};

void OracleGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  const env::GoalSpace& space = ctx.env.spec().goal;
  // Only a mix draws the coin, so the oracle as it is consumes the stream as before.
  if (mix_.uniform_share > 0.0 && rng.Uniform() < mix_.uniform_share) {
    for (int i = 0; i < space.dim; ++i) goal[i] = static_cast<float>(rng.Uniform(space.low[i], space.high[i]));
    ++uniform_drawn_;
    return;
  }
  const bool ok = ctx.env.SampleValidGoal(rng, goal);
  SSC_CHECK_MSG(ok, "env '" + ctx.env.spec().name + "' stopped providing oracle goals");
  if (!(mix_.share > 0.0) || rng.Uniform() >= mix_.share) return;
  // Rejection sampling; after kTries proposals the valid goal stays (counted, reported).
  constexpr int kTries = 1000;
  std::vector<float> base(goal.begin(), goal.end()), g(goal.size());
  for (int t = 0; t < kTries; ++t) {
    // near: a fresh valid goal each try (an interior one has no invalid goal within reach).
    if (mix_.near > 0.0 && t > 0) {
      SSC_CHECK_MSG(ctx.env.SampleValidGoal(rng, base), "env '" + ctx.env.spec().name + "' stopped providing oracle goals");
    }
    bool in_box = true;
    for (size_t i = 0; i < g.size(); ++i) {
      g[i] = mix_.near > 0.0 ? base[i] + static_cast<float>(rng.Uniform(-mix_.near, mix_.near))
                             : static_cast<float>(rng.Uniform(space.low[i], space.high[i]));
      in_box = in_box && g[i] >= space.low[i] && g[i] < space.high[i];
    }
    if (in_box && ctx.env.IsValidGoal(g) == std::optional<bool>(false)) {
      std::copy(g.begin(), g.end(), goal.begin());
      ++invalid_drawn_;
      return;
    }
  }
  ++invalid_exhausted_;
}

std::string OracleGoalSource::Report(JsonObject& metrics) {
  if (mix_.share > 0.0) {
    metrics.Add("oracle_invalid", JsonObject().Add("drawn", invalid_drawn_).Add("exhausted", invalid_exhausted_));
  }
  if (mix_.uniform_share > 0.0) metrics.Add("oracle_uniform", JsonObject().Add("drawn", uniform_drawn_));
  invalid_drawn_ = invalid_exhausted_ = uniform_drawn_ = 0;
  return "";
}

const GoalSourceRegistrar kOracle({
    /*kind=*/dds::kGoalOracle,
    /*doc=*/"the env's valid goals (optionally mixed with invalid or uniform ones: actor.oracle_*)",
    /*factory=*/[](env::Env& probe, const GoalSourceDeps& deps) -> Result<std::unique_ptr<GoalSource>> {
      OracleInvalidMix mix;
      if (deps.config != nullptr) {
        SSC_ASSIGN_OR_RETURN(mix, OracleInvalidMixKeys().Read(*deps.config));
      }
      SSC_RETURN_IF_ERROR(CheckSupported(probe, mix));
      return std::unique_ptr<GoalSource>(new OracleGoalSource(mix));
    }});

}  // namespace
}  // namespace ssc::actor
