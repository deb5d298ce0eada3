// Goal source "goal_gan": the newest Goal GAN generator from setter_learner and this actor's goal
// memory (goal_gan_goal_source.h). Newer generator parameters are applied between unrolls; with
// actor.wait_for_params it waits for the first snapshot, so every goal has a known version.
#include "actor/goal_gan_goal_source.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include <fmt/format.h>

#include "actor/goal_source.h"
#include "common/base/check.h"
#include "common/models/setter_models.h"
#include "common/nn/nn.h"
#include "common/process/process.h"

namespace ssc::actor {

GoalMemory::GoalMemory(int capacity, int goal_dim)
    : capacity_(capacity), goal_dim_(goal_dim), goals_(static_cast<size_t>(capacity) * static_cast<size_t>(goal_dim)) {
  SSC_CHECK_GE(capacity, 1);
  SSC_CHECK_GE(goal_dim, 1);
}

void GoalMemory::Add(std::span<const float> goal, Rng& rng) {
  SSC_CHECK_EQ(static_cast<int>(goal.size()), goal_dim_);
  ++added_;
  int slot = size_;
  if (size_ < capacity_) {
    ++size_;
  } else {
    slot = static_cast<int>(rng.UniformInt(static_cast<uint64_t>(capacity_)));
  }
  std::copy(goal.begin(), goal.end(), goals_.begin() + static_cast<std::ptrdiff_t>(slot) * goal_dim_);
}

void GoalMemory::Sample(Rng& rng, std::span<float> out) const {
  SSC_CHECK_GT(size_, 0);
  SSC_CHECK_EQ(static_cast<int>(out.size()), goal_dim_);
  const auto at = goals_.begin() + static_cast<std::ptrdiff_t>(rng.UniformInt(static_cast<uint64_t>(size_))) * goal_dim_;
  std::copy(at, at + goal_dim_, out.begin());
}

GoalGanSchedule::GoalGanSchedule(const GoalGanSourceOptions& options, int attempts, int goal_dim, uint64_t seed)
    : options_(options),
      attempts_(attempts),
      rng_(seed),
      memory_(options.memory_size, goal_dim),
      goal_(static_cast<size_t>(goal_dim)) {
  SSC_CHECK_GE(attempts, 1);
}

uint64_t GoalGanSchedule::Next(std::span<float> goal, const Generate& generate) {
  SSC_CHECK_EQ(goal.size(), goal_.size());
  if (left_ == 0) {
    ++id_;
    left_ = attempts_;
    if (memory_.size() > 0 && rng_.Uniform() < options_.memory_fraction) {
      memory_.Sample(rng_, goal_);
      ++from_memory_;
    } else {
      generate(goal_);
      ++generated_;
      // Bounded: an attempt that never ends (its actor stopping) must not grow this.
      if (undecided_.size() >= 4096) undecided_.erase(undecided_.begin());
      undecided_.push_back(id_);
    }
  }
  --left_;
  std::copy(goal_.begin(), goal_.end(), goal.begin());
  return id_;
}

void GoalGanSchedule::OnAttemptEnd(uint64_t id, std::span<const float> goal) {
  const auto it = std::find(undecided_.begin(), undecided_.end(), id);
  if (it == undecided_.end()) return;  // from the memory, or an attempt after the first to end
  undecided_.erase(it);
  if (rng_.Uniform() < options_.memory_insert_probability) memory_.Add(goal, rng_);
}

namespace {

class GoalGanGoalSource final : public GoalSource {
 public:
  GoalGanGoalSource(const models::GoalGanConfig& config, const GoalGanSourceOptions& options, int attempts,
                    process::Runtime& rt, uint64_t seed)
      : generator_(config, store_), schedule_(options, attempts, config.goal_dim, seed), noise_rng_(DeriveSeed(seed, 1)),
        rt_(rt) {
    store_.Initialize(0);  // replaced by the first snapshot before any goal (or by WaitUntilReady)
    graph_.SetGradEnabled(false);
    noise_.resize(static_cast<size_t>(config.goal_dim));
  }

  static Result<std::unique_ptr<GoalSource>> Create(const Config& cfg, const env::EnvSpec& spec, process::Runtime& rt) {
    SSC_ASSIGN_OR_RETURN(models::GoalGanConfig config, models::GoalGanConfig::FromConfig(cfg, spec.goal.low, spec.goal.high));
    SSC_ASSIGN_OR_RETURN(GoalGanSourceOptions options, GoalGanSourceOptions::FromConfig(cfg));
    SSC_ASSIGN_OR_RETURN(models::GoalGanLabelOptions labels, models::GoalGanLabelOptions::FromConfig(cfg));
    auto source = std::make_unique<GoalGanGoalSource>(config, options, labels.attempts, rt, rt.Seed(0x60A16A, true));
    SSC_ASSIGN_OR_RETURN(process::ParamSubscriber sub,
                         process::ParamSubscriber::Create(rt, dds::ParamsTopic::kSetter, "goal_gan generator",
                                                          source->store_.layout_hash(),
                                                          static_cast<size_t>(source->store_.num_floats()),
                                                          config.ParamsModel()));
    source->params_.emplace(std::move(sub));
    return std::unique_ptr<GoalSource>(std::move(source));
  }

  void Sample(const EpisodeContext&, Rng&, std::span<float> goal) override {
    goal_id_ = schedule_.Next(goal, [this](std::span<float> out) { Generate(out); });
  }
  dds::GoalSource kind() const override { return dds::kGoalGan; }
  int64_t version() const override { return params_->version(); }
  uint64_t goal_id() const override { return goal_id_; }

  Status WaitUntilReady(double report_s) override { return params_->WaitForFirst(rt_, report_s, Loader()); }

  Status OnUnrollBoundary() override {
    Result<bool> got = params_->Poll(0.0, Loader());
    if (!got.ok() && got.status().code() != StatusCode::kCancelled) return got.status();
    return Status::Ok();
  }

  void OnEpisodeEnd(const EpisodeOutcome& outcome) override { schedule_.OnAttemptEnd(outcome.goal_id, outcome.goal); }

  std::string Report(JsonObject& metrics) override {
    metrics.Add("goal_gan", JsonObject()
                                .Add("memory", schedule_.memory().size())
                                .Add("memory_added", schedule_.memory().added())
                                .Add("generated", schedule_.generated())
                                .Add("from_memory", schedule_.from_memory())
                                .Add("param_updates", params_->applied()));
    return fmt::format("memory {}", schedule_.memory().size());
  }

 private:
  process::ParamLoader Loader() {
    return [this](std::span<const float> blob, uint64_t hash) { return store_.LoadSnapshot(blob, hash); };
  }
  // G(z), z ~ N(0, I) of the goal's dimension (appendix D).
  void Generate(std::span<float> out) {
    for (float& z : noise_) z = static_cast<float>(noise_rng_.Normal());
    graph_.Reset();
    const nn::Tensor g = generator_.Generate(graph_, graph_.Constant({1, static_cast<int64_t>(noise_.size())}, noise_));
    std::copy(g.data(), g.data() + out.size(), out.begin());
  }

  nn::ParamStore store_;  // the generator's parameters, the published blob's layout
  models::GoalGanGenerator generator_;
  GoalGanSchedule schedule_;
  Rng noise_rng_;
  process::Runtime& rt_;
  std::optional<process::ParamSubscriber> params_;
  nn::Graph graph_;
  std::vector<float> noise_;
  uint64_t goal_id_ = 0;
};

const GoalSourceRegistrar kGoalGan({
    /*kind=*/dds::kGoalGan,
    /*doc=*/"the newest Goal GAN generator from setter_learner (setter.algorithm goal_gan) and a goal memory",
    /*factory=*/[](env::Env& probe, const GoalSourceDeps& deps) -> Result<std::unique_ptr<GoalSource>> {
      if (deps.config == nullptr || deps.runtime == nullptr) {
        return FailedPrecondition("actor.goal_source 'goal_gan' needs the actor's config and DDS runtime");
      }
      return GoalGanGoalSource::Create(*deps.config, probe.spec(), *deps.runtime);
    }});

}  // namespace
}  // namespace ssc::actor
