#include "actor/goal_source.h"

#include <vector>

#include "common/base/check.h"

namespace ssc::actor {

void UniformGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  const env::GoalSpace& space = ctx.env.spec().goal;
  SSC_CHECK_EQ(static_cast<int>(goal.size()), space.dim);
  for (int i = 0; i < space.dim; ++i) goal[i] = static_cast<float>(rng.Uniform(space.low[i], space.high[i]));
}

Status OracleGoalSource::CheckSupported(const env::Env& env) {
  // Probe on a copy of a fixed stream: the actor's own rng is not consumed.
  Rng probe(0);
  std::vector<float> goal(static_cast<size_t>(env.spec().goal.dim));
  if (!env.SampleValidGoal(probe, goal)) {
    return FailedPrecondition("env '" + env.spec().name +
                              "' has no oracle goals (SampleValidGoal is unsupported); use actor.goal_source=uniform");
  }
  return Status::Ok();
}

void OracleGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  const bool ok = ctx.env.SampleValidGoal(rng, goal);
  SSC_CHECK_MSG(ok, "env '" + ctx.env.spec().name + "' stopped providing oracle goals");
}

void DesiredGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  ctx.env.SampleDesiredGoal(rng, goal);
}

Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe) {
  if (name == dds::GoalSourceName(dds::kGoalUniform)) return std::unique_ptr<GoalSource>(new UniformGoalSource());
  if (name == dds::GoalSourceName(dds::kGoalOracle)) {
    SSC_RETURN_IF_ERROR(OracleGoalSource::CheckSupported(probe));
    return std::unique_ptr<GoalSource>(new OracleGoalSource());
  }
  if (name == dds::GoalSourceName(dds::kGoalDesired)) return std::unique_ptr<GoalSource>(new DesiredGoalSource());
  // The schema's constraint on actor.goal_source lists the sources that exist.
  return InvalidArgument("actor.goal_source '" + name + "' has no implementation in this actor");
}

}  // namespace ssc::actor
