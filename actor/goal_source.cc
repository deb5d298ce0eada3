#include "actor/goal_source.h"

#include <algorithm>
#include <vector>

#include <fmt/format.h>

#include "common/base/check.h"
#include "common/models/setter_net.h"
#include "common/process/process.h"

namespace ssc::actor {

void UniformGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  const env::GoalSpace& space = ctx.env.spec().goal;
  SSC_CHECK_EQ(static_cast<int>(goal.size()), space.dim);
  for (int i = 0; i < space.dim; ++i) goal[i] = static_cast<float>(rng.Uniform(space.low[i], space.high[i]));
}

Status OracleGoalSource::CheckSupported(const env::Env& env, const OracleInvalidMix& mix) {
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

void OracleGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  const bool ok = ctx.env.SampleValidGoal(rng, goal);
  SSC_CHECK_MSG(ok, "env '" + ctx.env.spec().name + "' stopped providing oracle goals");
  if (!(mix_.share > 0.0) || rng.Uniform() >= mix_.share) return;
  // Rejection sampling; after kTries proposals the valid goal stays (counted, reported).
  constexpr int kTries = 1000;
  const env::GoalSpace& space = ctx.env.spec().goal;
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
  if (!(mix_.share > 0.0)) return "";
  metrics.Add("oracle_invalid", JsonObject().Add("drawn", invalid_drawn_).Add("exhausted", invalid_exhausted_));
  invalid_drawn_ = invalid_exhausted_ = 0;
  return "";
}

void DesiredGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  ctx.env.SampleDesiredGoal(rng, goal);
}

SetterGoalSource::SetterGoalSource(std::unique_ptr<models::SetterNet> net,
                                   std::unique_ptr<process::ParamSubscriber> params, process::Runtime& rt,
                                   double density_cap)
    : net_(std::move(net)), params_(std::move(params)), rt_(rt),
      z_(static_cast<size_t>(net_->config().goal_dim())) {
  if (density_cap > 0.0) cap_.emplace(DensityCap::Options{.cap = density_cap});
}
SetterGoalSource::~SetterGoalSource() = default;

Result<std::unique_ptr<GoalSource>> SetterGoalSource::Create(const Config& cfg, const env::EnvSpec& spec,
                                                             process::Runtime& rt) {
  const models::SetterEnvSpec setter_spec{spec.goal.low, spec.goal.high, env::kConditioningSize,
                                          spec.height, spec.width, spec.channels};
  SSC_ASSIGN_OR_RETURN(models::SetterNetConfig net_config, models::SetterNetConfig::FromConfig(cfg, setter_spec));
  auto net = std::make_unique<models::SetterNet>(net_config);
  SSC_ASSIGN_OR_RETURN(process::ParamSubscriber sub,
                       process::ParamSubscriber::Create(rt, dds::ParamsTopic::kSetter, "setter", net->layout_hash(),
                                                        net->num_params(), net_config.ParamsModel()));
  return std::unique_ptr<GoalSource>(
      new SetterGoalSource(std::move(net), std::make_unique<process::ParamSubscriber>(std::move(sub)), rt,
                           cfg.Float("actor.setter_density_cap")));
}

int64_t SetterGoalSource::version() const { return params_->version(); }

void SetterGoalSource::Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) {
  if (!cap_) {
    net_->Sample(ctx.feasibility, ctx.conditioning, ctx.first_observation, rng, goal);
    return;
  }
  cap_->Sample(ctx.feasibility, rng, [&](std::span<float> g) {
    for (float& v : z_) v = static_cast<float>(rng.Normal());
    return net_->Generate(ctx.feasibility, z_, ctx.conditioning, ctx.first_observation, g);
  }, goal);
}

std::string SetterGoalSource::Report(JsonObject& metrics) {
  if (!cap_) return "";
  const DensityCap::Counts& c = cap_->counts();
  const double per_goal = static_cast<double>(c.proposals) / static_cast<double>(std::max<int64_t>(1, c.goals));
  metrics.Add("density_cap", JsonObject()
                                 .Add("goals", c.goals)
                                 .Add("proposals_per_goal", per_goal)
                                 .Add("exhausted", c.exhausted)
                                 .Add("entropy_f0.5_0.6", cap_->entropy(0.55f)));  // running estimate
  cap_->ResetCounts();
  return fmt::format(" density cap {:.2f} proposals/goal", per_goal);
}

Status SetterGoalSource::WaitUntilReady(double report_s) {
  return params_->WaitForFirst(rt_, report_s, [this](std::span<const float> blob, uint64_t hash) {
    return net_->Load(blob, hash);
  });
}

Status SetterGoalSource::OnUnrollBoundary() {
  Result<bool> got = params_->Poll(0.0, [this](std::span<const float> blob, uint64_t hash) {
    return net_->Load(blob, hash);
  });
  if (!got.ok() && got.status().code() != StatusCode::kCancelled) return got.status();
  return Status::Ok();
}

Result<std::unique_ptr<GoalSource>> MakeGoalSource(const std::string& name, env::Env& probe,
                                                   const GoalSourceDeps& deps) {
  if (name == dds::GoalSourceName(dds::kGoalSetter)) {
    if (deps.config == nullptr || deps.runtime == nullptr) {
      return FailedPrecondition("actor.goal_source 'setter' needs the actor's config and DDS runtime");
    }
    return SetterGoalSource::Create(*deps.config, probe.spec(), *deps.runtime);
  }
  if (name == dds::GoalSourceName(dds::kGoalUniform)) return std::unique_ptr<GoalSource>(new UniformGoalSource());
  if (name == dds::GoalSourceName(dds::kGoalOracle)) {
    OracleInvalidMix mix;
    if (deps.config != nullptr) {
      mix.share = deps.config->Float("actor.oracle_invalid_share");
      mix.near = deps.config->Float("actor.oracle_invalid_near");
    }
    SSC_RETURN_IF_ERROR(OracleGoalSource::CheckSupported(probe, mix));
    return std::unique_ptr<GoalSource>(new OracleGoalSource(mix));
  }
  if (name == dds::GoalSourceName(dds::kGoalDesired)) return std::unique_ptr<GoalSource>(new DesiredGoalSource());
  // The schema's constraint on actor.goal_source lists the sources that exist.
  return InvalidArgument("actor.goal_source '" + name + "' has no implementation in this actor");
}

}  // namespace ssc::actor
