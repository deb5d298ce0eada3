#include "setter_learner/goal_gan_trainer.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/base/check.h"

namespace ssc::setter {

using nn::Tensor;

// ------------------------------------------------------------------------------ GoalLabeler

GoalLabeler::GoalLabeler(const models::GoalGanLabelOptions& options, int64_t max_pending)
    : options_(options), max_pending_(max_pending) {
  SSC_CHECK_GE(options.attempts, 1);
  SSC_CHECK_GE(max_pending, 1);
}

std::optional<LabelledGoal> GoalLabeler::Add(uint32_t actor_id, uint64_t run_id, uint64_t goal_id,
                                             std::span<const float> goal, bool success) {
  const Key key{actor_id, run_id, goal_id};
  auto it = pending_.find(key);
  if (it == pending_.end()) {
    if (static_cast<int64_t>(pending_.size()) >= max_pending_) {
      pending_.erase(by_order_.begin()->second);
      by_order_.erase(by_order_.begin());
      ++dropped_;
    }
    it = pending_.emplace(key, Pending{{goal.begin(), goal.end()}, 0, 0, next_order_}).first;
    by_order_.emplace(next_order_++, key);
  }
  Pending& p = it->second;
  ++p.attempts;
  p.successes += success ? 1 : 0;
  if (p.attempts < options_.attempts) return std::nullopt;
  LabelledGoal out{std::move(p.goal), options_.Intermediate(p.successes)};
  by_order_.erase(p.order);
  pending_.erase(it);
  ++labelled_;
  intermediate_ += out.intermediate ? 1 : 0;
  return out;
}

// --------------------------------------------------------------------------- GoalGanTrainer

GoalGanTrainer::GoalGanTrainer(const models::GoalGanConfig& config, const GoalGanOptions& options, uint64_t seed)
    : config_(config),
      options_(options),
      generator_(config, gen_store_, "gan_generator"),
      discriminator_(config, disc_store_, "gan_discriminator"),
      rng_(DeriveSeed(seed, 100)) {
  SSC_CHECK_GE(options.batch_size, 1);
  gen_store_.Initialize(DeriveSeed(seed, 1));
  disc_store_.Initialize(DeriveSeed(seed, 2));
  gen_opt_ = std::make_unique<nn::Adam>(gen_store_, options.adam);
  disc_opt_ = std::make_unique<nn::Adam>(disc_store_, options.adam);
}

NamedScalars GoalGanTrainer::Update(std::span<const float> goals, std::span<const float> labels, int64_t n) {
  const int64_t d = config_.goal_dim;
  SSC_CHECK_EQ(static_cast<int64_t>(goals.size()), n * d);
  SSC_CHECK_EQ(static_cast<int64_t>(labels.size()), n);
  NamedScalars st;

  // Discriminator: the labelled goals towards b (intermediate) or a (not), as many generated
  // goals towards a.
  std::vector<float> fake = Sample(static_cast<int>(n));
  std::vector<float> x(goals.begin(), goals.end());
  x.insert(x.end(), fake.begin(), fake.end());
  std::vector<float> target(static_cast<size_t>(2 * n), options_.lsgan_a);
  double intermediate = 0;
  for (int64_t i = 0; i < n; ++i) {
    const bool y = labels[static_cast<size_t>(i)] > 0.5f;
    if (y) target[static_cast<size_t>(i)] = options_.lsgan_b;
    intermediate += y ? 1 : 0;
  }
  graph_.Reset();
  disc_store_.ZeroGrad();
  const Tensor scores = discriminator_.Score(graph_, graph_.Constant({2 * n, d}, x));
  const Tensor d_loss = nn::Mean(nn::SquaredError(scores, graph_.Constant({2 * n, 1}, target)));
  double on_labelled = 0, on_generated = 0;
  for (int64_t i = 0; i < n; ++i) {
    on_labelled += scores.data()[i];
    on_generated += scores.data()[n + i];
  }
  st.Add("gan.d_loss", d_loss.item());
  st.Add("gan.d_labelled", on_labelled / static_cast<double>(n));
  st.Add("gan.d_generated", on_generated / static_cast<double>(n));
  st.Add("gan.intermediate_fraction", intermediate / static_cast<double>(n));
  graph_.Backward(d_loss);
  disc_opt_->Step(disc_store_);

  // Generator: fresh noise, D(G(z)) towards c through the updated discriminator (whose
  // gradient this leaves behind is zeroed before its next update).
  noise_.resize(static_cast<size_t>(n * d));
  for (float& z : noise_) z = static_cast<float>(rng_.Normal());
  graph_.Reset();
  gen_store_.ZeroGrad();
  const Tensor generated = generator_.Generate(graph_, graph_.Constant({n, d}, noise_));
  const Tensor g_scores = discriminator_.Score(graph_, generated);
  const Tensor g_loss = nn::Mean(nn::Square(g_scores - options_.lsgan_c));
  st.Add("gan.g_loss", g_loss.item());
  graph_.Backward(g_loss);
  gen_opt_->Step(gen_store_);
  return st;
}

NamedScalars GoalGanTrainer::Step(std::span<const LabelledGoal> batch) {
  SSC_CHECK(!batch.empty());
  const int64_t n = static_cast<int64_t>(batch.size());
  goals_.clear();
  labels_.clear();
  for (const LabelledGoal& g : batch) {
    SSC_CHECK_EQ(static_cast<int>(g.goal.size()), config_.goal_dim);
    goals_.insert(goals_.end(), g.goal.begin(), g.goal.end());
    labels_.push_back(g.intermediate ? 1.f : 0.f);
  }
  NamedScalars st = Update(goals_, labels_, n);
  ++steps_;
  return st;
}

void GoalGanTrainer::PretrainUniform(int steps) {
  const int64_t n = options_.batch_size, d = config_.goal_dim;
  std::vector<float> goals(static_cast<size_t>(n * d)), labels(static_cast<size_t>(n), 1.f);
  for (int s = 0; s < steps; ++s) {
    for (int64_t i = 0; i < n; ++i)
      for (int64_t k = 0; k < d; ++k)
        goals[static_cast<size_t>(i * d + k)] = static_cast<float>(
            rng_.Uniform(config_.low[static_cast<size_t>(k)], config_.high[static_cast<size_t>(k)]));
    (void)Update(goals, labels, n);
  }
}

std::vector<float> GoalGanTrainer::Generate(std::span<const float> noise) {
  const int64_t d = config_.goal_dim, n = static_cast<int64_t>(noise.size()) / d;
  SSC_CHECK_EQ(n * d, static_cast<int64_t>(noise.size()));
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const Tensor g = generator_.Generate(graph_, graph_.Constant({n, d}, noise));
  return std::vector<float>(g.data(), g.data() + n * d);
}

std::vector<float> GoalGanTrainer::Sample(int n) {
  std::vector<float> z(static_cast<size_t>(n) * static_cast<size_t>(config_.goal_dim));
  for (float& v : z) v = static_cast<float>(rng_.Normal());
  return Generate(z);
}

std::vector<float> GoalGanTrainer::Scores(std::span<const float> goals) {
  const int64_t d = config_.goal_dim, n = static_cast<int64_t>(goals.size()) / d;
  SSC_CHECK_EQ(n * d, static_cast<int64_t>(goals.size()));
  graph_.Reset();
  nn::NoGradGuard no_grad(graph_);
  const Tensor s = discriminator_.Score(graph_, graph_.Constant({n, d}, goals));
  return std::vector<float>(s.data(), s.data() + n);
}

std::vector<nn::ParamEntry> GoalGanTrainer::CombinedLayout() const {
  std::vector<nn::ParamEntry> out;
  int64_t offset = 0;
  for (const nn::ParamStore* s : {&gen_store_, &disc_store_})
    for (const nn::ParamEntry& e : s->entries()) {
      out.push_back(e);
      out.back().offset = offset;
      offset += e.shape.size();
    }
  return out;
}

std::string GoalGanTrainer::Metadata() const {
  return fmt::format("{} lsgan={:.9g},{:.9g},{:.9g}", config_.ParamsModel(), static_cast<double>(options_.lsgan_a),
                     static_cast<double>(options_.lsgan_b), static_cast<double>(options_.lsgan_c));
}

nn::Checkpoint GoalGanTrainer::MakeCheckpoint() const {
  nn::Checkpoint ckpt;
  ckpt.layout = CombinedLayout();
  ckpt.layout_hash = nn::LayoutHash(ckpt.layout);
  for (const nn::ParamStore* s : {&gen_store_, &disc_store_})
    ckpt.params.insert(ckpt.params.end(), s->values().begin(), s->values().end());
  ckpt.optimizer_kind = "adam";
  ckpt.optimizer_steps = gen_opt_->steps();
  for (const nn::Adam* a : {gen_opt_.get(), disc_opt_.get()}) {
    const std::vector<float> slots = a->StateSlots();
    ckpt.optimizer_slots.insert(ckpt.optimizer_slots.end(), slots.begin(), slots.end());
  }
  ckpt.counters["adam_steps/gan_generator"] = gen_opt_->steps();
  ckpt.counters["adam_steps/gan_discriminator"] = disc_opt_->steps();
  ckpt.counters["gan_steps"] = steps_;
  ckpt.rng = rng_.GetState();
  ckpt.metadata = Metadata();
  return ckpt;
}

Status GoalGanTrainer::Restore(const nn::Checkpoint& ckpt) {
  const uint64_t hash = nn::LayoutHash(CombinedLayout());
  if (ckpt.layout_hash != hash)
    return InvalidArgument(fmt::format("Goal GAN checkpoint layout mismatch: expected hash {:016x}, got {:016x} (another "
                                       "goal_gan.generator_hidden / discriminator_hidden, or not a Goal GAN checkpoint)",
                                       hash, ckpt.layout_hash));
  const size_t gen = static_cast<size_t>(gen_store_.num_floats()), disc = static_cast<size_t>(disc_store_.num_floats());
  if (ckpt.params.size() != gen + disc)
    return InvalidArgument(fmt::format("Goal GAN checkpoint has {} parameters, expected {}", ckpt.params.size(), gen + disc));
  if (ckpt.optimizer_kind != "adam" || ckpt.optimizer_slots.size() != 2 * (gen + disc))
    return InvalidArgument("Goal GAN checkpoint optimizer state is not two Adam optimizers of this layout");
  for (const char* c : {"adam_steps/gan_generator", "adam_steps/gan_discriminator", "gan_steps"})
    if (!ckpt.counters.contains(c)) return DataLoss(std::string("Goal GAN checkpoint has no '") + c + "' counter");
  if (!ckpt.rng) return DataLoss("Goal GAN checkpoint has no RNG state");
  if (ckpt.metadata != Metadata())
    return InvalidArgument("Goal GAN checkpoint was written as '" + ckpt.metadata + "', this config is '" + Metadata() + "'");
  const std::span<const float> params(ckpt.params), slots(ckpt.optimizer_slots);
  SSC_RETURN_IF_ERROR(gen_store_.LoadSnapshot(params.subspan(0, gen), gen_store_.layout_hash()));
  SSC_RETURN_IF_ERROR(disc_store_.LoadSnapshot(params.subspan(gen, disc), disc_store_.layout_hash()));
  SSC_RETURN_IF_ERROR(gen_opt_->LoadState(ckpt.counters.at("adam_steps/gan_generator"), slots.subspan(0, 2 * gen)));
  SSC_RETURN_IF_ERROR(
      disc_opt_->LoadState(ckpt.counters.at("adam_steps/gan_discriminator"), slots.subspan(2 * gen, 2 * disc)));
  steps_ = ckpt.counters.at("gan_steps");
  rng_.SetState(*ckpt.rng);
  return Status::Ok();
}

}  // namespace ssc::setter
