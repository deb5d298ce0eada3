// Goal source "setter": the newest setter from setter_learner (paper appendix A.2, "Solver-Actor
// loop"): a goal S(z, f) for the episode's f, conditioned on its first observation when the
// setter is (setter.conditioning); newer setter parameters are applied between unrolls. With
// actor.wait_for_params it waits for the first snapshot, so every setter goal has a known
// version; if the setter learner goes away it keeps using the last one it had.
#include <memory>

#include "actor/goal_source.h"
#include "common/models/setter_net.h"
#include "common/process/process.h"

namespace ssc::actor {
namespace {

class SetterGoalSource final : public GoalSource {
 public:
  SetterGoalSource(std::unique_ptr<models::SetterNet> net, process::ParamSubscriber params, process::Runtime& rt)
      : net_(std::move(net)), params_(std::move(params)), rt_(rt) {}

  static Result<std::unique_ptr<GoalSource>> Create(const Config& cfg, const env::EnvSpec& spec,
                                                    process::Runtime& rt) {
    SSC_ASSIGN_OR_RETURN(models::SetterNetConfig net_config,
                         models::SetterNetConfig::FromConfig(cfg, models::SetterEnvSpec::Of(spec)));
    auto net = std::make_unique<models::SetterNet>(net_config);
    SSC_ASSIGN_OR_RETURN(process::ParamSubscriber sub,
                         process::ParamSubscriber::Create(rt, dds::ParamsTopic::kSetter, "setter", net->layout_hash(),
                                                          net->num_params(), net_config.ParamsModel()));
    return std::unique_ptr<GoalSource>(new SetterGoalSource(std::move(net), std::move(sub), rt));
  }

  void Sample(const EpisodeContext& ctx, Rng& rng, std::span<float> goal) override {
    net_->Sample(ctx.feasibility, ctx.conditioning, ctx.first_observation, rng, goal);
  }
  dds::GoalSource kind() const override { return dds::kGoalSetter; }
  int64_t version() const override { return params_.version(); }

  Status WaitUntilReady(double report_s) override {
    return params_.WaitForFirst(rt_, report_s, [this](std::span<const float> blob, uint64_t hash) {
      return net_->Load(blob, hash);
    });
  }

  Status OnUnrollBoundary() override {
    Result<bool> got = params_.Poll(0.0, [this](std::span<const float> blob, uint64_t hash) {
      return net_->Load(blob, hash);
    });
    if (!got.ok() && got.status().code() != StatusCode::kCancelled) return got.status();
    return Status::Ok();
  }

 private:
  std::unique_ptr<models::SetterNet> net_;
  process::ParamSubscriber params_;
  process::Runtime& rt_;
};

const GoalSourceRegistrar kSetter({
    /*kind=*/dds::kGoalSetter,
    /*doc=*/"the newest setter from setter_learner (needs the actor's DDS runtime)",
    /*factory=*/[](env::Env& probe, const GoalSourceDeps& deps) -> Result<std::unique_ptr<GoalSource>> {
      if (deps.config == nullptr || deps.runtime == nullptr) {
        return FailedPrecondition("actor.goal_source 'setter' needs the actor's config and DDS runtime");
      }
      return SetterGoalSource::Create(*deps.config, probe.spec(), *deps.runtime);
    }});

}  // namespace
}  // namespace ssc::actor
