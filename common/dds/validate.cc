#include "common/dds/validate.h"

#include <cmath>
#include <span>
#include <type_traits>
#include <vector>

#include <fmt/format.h>

#include "common/base/check.h"
#include "common/base/log.h"
#include "common/base/words.h"
#include "common/dds/trajectory_sample.h"

namespace ssc::dds {
namespace {

void SetDetail(std::string* out, std::string s) {
  if (out) *out = std::move(s);
}

// Exact-length check: shorter (or any mismatch) is bad_length, longer is oversized.
std::string_view LengthReason(uint64_t got, uint64_t want, std::string_view field, std::string* detail) {
  if (got == want) return {};
  SetDetail(detail, fmt::format("{} has {} elements, expected {}", field, got, want));
  return got > want ? "oversized" : "bad_length";
}

std::string_view Finite(std::span<const float> values, std::string_view field, std::string* detail) {
  for (float v : values) {
    if (!std::isfinite(v)) {
      SetDetail(detail, fmt::format("{} holds a non-finite value", field));
      return "non_finite";
    }
  }
  return {};
}

#define SSC_REJECT_IF(expr)            \
  do {                                 \
    std::string_view r_ = (expr);      \
    if (!r_.empty()) return r_;        \
  } while (0)

std::string_view Schema(uint32_t schema, std::string* detail) {
  if (schema == kSchemaVersion) return {};
  SetDetail(detail, fmt::format("schema {} (this build speaks {})", schema, kSchemaVersion));
  return "wrong_schema";
}

// Records `value` under `key`, first forgetting an arbitrary entry when the map is full.
template <class Map, class Key, class Value>
void Remember(Map& m, const Key& key, const Value& value) {
  auto it = m.find(key);
  if (it != m.end()) {
    it->second = value;
    return;
  }
  if (m.size() >= kMaxTrackedWriters) m.erase(m.begin());
  m.emplace(key, value);
}

std::string_view Ordered(std::map<std::pair<uint32_t, uint64_t>, uint64_t>& last, uint32_t actor,
                         uint64_t run, uint64_t seq, bool commit, std::string* detail) {
  auto it = last.find({actor, run});
  if (it != last.end() && seq <= it->second) {
    SetDetail(detail, fmt::format("actor {} run {:x}: sequence {} after {}", actor, run, seq, it->second));
    return "old_sequence";
  }
  if (commit) Remember(last, std::pair{actor, run}, seq);
  return {};
}

// `reason` if a goal of `goals` lies outside `box` (see GoalBox::FirstOutside).
std::string_view InBox(const GoalBox& box, std::span<const float> goals, std::string_view field,
                       std::string_view reason, std::string* detail) {
  const int64_t i = box.FirstOutside(goals);
  if (i < 0) return {};
  const size_t g = box.low.size();
  const size_t d = static_cast<size_t>(i) % g;
  SetDetail(detail, fmt::format("{}[{}] = {} outside the goal box [{}, {}] (margin {} of its width)", field, i,
                                goals[static_cast<size_t>(i)], box.low[d], box.high[d], kGoalBoxMargin));
  return reason;
}

// A version field: -1 means "no parameters yet", anything below is invalid.
std::string_view Version(int64_t v, int64_t min, std::string_view field, std::string* detail) {
  if (v >= min) return {};
  SetDetail(detail, fmt::format("{} {} below {}", field, v, min));
  return "bad_version";
}

// "model 'setter' publishes setter.edge_margin=0.02 where this process has setter.edge_margin=0.01":
// the first word of the two space-separated names that differs.
std::string ModelDifference(std::string_view got, std::string_view want) {
  const std::vector<std::string_view> g = SplitWords(got);
  const std::string_view name = g.empty() ? std::string_view("") : g.front();
  if (const auto d = FirstDifferentWord(got, want))
    return fmt::format("model '{}' publishes {} where this process has {}", name, d->first, d->second);
  return fmt::format("model '{}' differs only in spacing from '{}'", got, want);
}

bool CountIfRejected(RejectCounters& counters, std::string_view topic, std::string_view reason,
                     const std::string& detail) {
  if (reason.empty()) return true;
  counters.Count(topic, reason, detail);
  return false;
}

}  // namespace

// ---------------------------------------------------------------- GoalBox

int64_t GoalBox::FirstOutside(std::span<const float> goals) const {
  const size_t g = low.size();
  if (g == 0) return -1;
  for (size_t i = 0; i < goals.size(); ++i) {
    const size_t d = i % g;
    const float slack = kGoalBoxMargin * (high[d] - low[d]);
    // Written so that NaN fails the test.
    if (!(goals[i] >= low[d] - slack && goals[i] <= high[d] + slack)) return static_cast<int64_t>(i);
  }
  return -1;
}

// ---------------------------------------------------------------- RejectCounters

void RejectCounters::Count(std::string_view topic, std::string_view reason, std::string_view detail) {
  bool first = false;
  {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = counts_.find(reason);
    if (it == counts_.end()) {
      counts_.emplace(std::string(reason), 1);
      first = true;
    } else {
      ++it->second;
    }
  }
  if (first) {
    log::Warn("dropping bad {} sample ({}): {} (further '{}' drops are only counted)", topic, reason,
              detail, reason);
  }
}

uint64_t RejectCounters::Get(std::string_view reason) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = counts_.find(reason);
  return it == counts_.end() ? 0 : it->second;
}

uint64_t RejectCounters::Total() const {
  std::lock_guard<std::mutex> lock(mu_);
  uint64_t n = 0;
  for (const auto& [k, v] : counts_) n += v;
  return n;
}

std::map<std::string, uint64_t> RejectCounters::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return {counts_.begin(), counts_.end()};
}

JsonObject RejectCounters::ToJson() const {
  JsonObject o;
  for (const auto& [k, v] : Snapshot()) o.Add(k, v);
  return o;
}

// ---------------------------------------------------------------- Trajectory

TrajectoryValidator::TrajectoryValidator(TrajectoryShape shape, std::shared_ptr<RejectCounters> counters,
                                         GoalBox goal_box)
    : shape_(shape), counters_(std::move(counters)), goal_box_(std::move(goal_box)) {
  SSC_CHECK(goal_box_.empty() || (goal_box_.low.size() == size_t(shape_.goal_dim) &&
                                  goal_box_.high.size() == goal_box_.low.size()));
}

std::string_view TrajectoryValidator::Check(const Trajectory& t, std::string* detail) {
  const TrajectoryShape& s = shape_;
  SSC_REJECT_IF(Schema(t.schema, detail));
  const TrajectoryView v = ViewOf(t);
  if (v.shape != s) {
    const TrajectoryShape& h = v.shape;
    SetDetail(detail, fmt::format("header T,H,W,C,A,G,S = {},{},{},{},{},{},{}, expected {},{},{},{},{},{},{}",
                                  h.unroll_length, h.height, h.width, h.channels, h.num_actions, h.goal_dim,
                                  h.state_size, s.unroll_length, s.height, s.width, s.channels, s.num_actions,
                                  s.goal_dim, s.state_size));
    return "bad_shape";
  }
  SSC_REJECT_IF(VisitTrajectorySpans([&](auto member, const char* name, auto size) {
    return LengthReason((v.*member).size(), (s.*size)(), name, detail);
  }));
  SSC_REJECT_IF(VisitTrajectorySpans([&](auto member, const char* name, auto) {
    if constexpr (std::is_same_v<std::remove_cvref_t<decltype(v.*member)>, std::span<const float>>) {
      return Finite(v.*member, name, detail);
    }
    return std::string_view();
  }));
  for (float d : v.discounts) {
    if (d < 0.f || d > 1.f) {
      SetDetail(detail, fmt::format("discount {} outside [0, 1]", d));
      return "bad_discount";
    }
  }
  // The learner bootstraps a cut step and relies on its discount and the next episode start
  // to stop the trace there.
  for (size_t t = 0; t < v.truncated.size(); ++t) {
    if (v.truncated[t] && (v.discounts[t] != 0.f || !v.episode_start[t + 1])) {
      SetDetail(detail, fmt::format("step {} truncated with discount {} and episode_start[{}] = {}", t,
                                    v.discounts[t], t + 1, v.episode_start[t + 1]));
      return "bad_truncation";
    }
  }
  for (int32_t a : v.actions) {
    if (a < 0 || a >= s.num_actions) {
      SetDetail(detail, fmt::format("action {} outside [0, {})", a, s.num_actions));
      return "bad_action";
    }
  }
  SSC_REJECT_IF(InBox(goal_box_, v.goals, "goals", "goal_out_of_box", detail));
  SSC_REJECT_IF(Version(t.policy_version, -1, "policy_version", detail));
  return Ordered(last_sequence_, t.actor_id, t.run_id, t.sequence, /*commit=*/true, detail);
}

bool TrajectoryValidator::Accept(const Trajectory& t) {
  std::string detail;
  return CountIfRejected(*counters_, kTrajectoryTopic, Check(t, &detail), detail);
}

// ---------------------------------------------------------------- EpisodeResult

EpisodeValidator::EpisodeValidator(EpisodeShape shape, std::shared_ptr<RejectCounters> counters)
    : shape_(std::move(shape)), counters_(std::move(counters)) {
  const GoalBox& b = shape_.goal_box;
  SSC_CHECK(b.empty() || (b.low.size() == size_t(shape_.goal_dim) && b.high.size() == b.low.size()));
}

std::string_view EpisodeValidator::Check(const EpisodeResult& e, std::string* detail) {
  const EpisodeShape& s = shape_;
  SSC_REJECT_IF(Schema(e.schema, detail));
  const uint64_t frame = uint64_t(s.height) * s.width * s.channels;
  if (e.first_observation._length != 0) {
    if (e.obs_height != s.height || e.obs_width != s.width || e.obs_channels != s.channels) {
      SetDetail(detail, fmt::format("first observation {}x{}x{}, expected {}x{}x{}", e.obs_height, e.obs_width,
                                    e.obs_channels, s.height, s.width, s.channels));
      return "bad_shape";
    }
    SSC_REJECT_IF(LengthReason(e.first_observation._length, frame, "first_observation", detail));
  }
  if (e.conditioning._length != 0) {
    SSC_REJECT_IF(LengthReason(e.conditioning._length, uint64_t(s.cond_size), "conditioning", detail));
  }
  SSC_REJECT_IF(LengthReason(e.goal._length, uint64_t(s.goal_dim), "goal", detail));
  if (e.has_achieved_goal || e.achieved_goal._length != 0) {
    SSC_REJECT_IF(LengthReason(e.achieved_goal._length, uint64_t(s.goal_dim), "achieved_goal", detail));
  }
  if (e.desired_goal._length != 0) {
    SSC_REJECT_IF(LengthReason(e.desired_goal._length, uint64_t(s.goal_dim), "desired_goal", detail));
  }
  SSC_REJECT_IF(Finite(AsSpan(e.conditioning), "conditioning", detail));
  SSC_REJECT_IF(Finite(AsSpan(e.goal), "goal", detail));
  SSC_REJECT_IF(Finite(AsSpan(e.achieved_goal), "achieved_goal", detail));
  SSC_REJECT_IF(Finite(AsSpan(e.desired_goal), "desired_goal", detail));
  if (!std::isfinite(e.feasibility) || !std::isfinite(e.reward)) {
    SetDetail(detail, "feasibility or reward is not finite");
    return "non_finite";
  }
  if (e.feasibility < 0.f || e.feasibility > 1.f) {
    SetDetail(detail, fmt::format("feasibility {} outside [0, 1]", e.feasibility));
    return "bad_feasibility";
  }
  if (!IsKnownGoalSource(static_cast<int>(e.goal_source))) {
    SetDetail(detail, fmt::format("goal_source {} unknown", int(e.goal_source)));
    return "bad_goal_source";
  }
  // The Goal GAN labels a goal from all its attempts, found by this id (paper appendix D);
  // no other source repeats a goal.
  if ((e.goal_source == kGoalGan) != (e.goal_id != 0)) {
    SetDetail(detail, fmt::format("goal_id {} with goal_source {}", e.goal_id, GoalSourceName(e.goal_source)));
    return "bad_goal_id";
  }
  SSC_REJECT_IF(InBox(s.goal_box, AsSpan(e.goal), "goal", "goal_out_of_box", detail));
  SSC_REJECT_IF(InBox(s.goal_box, AsSpan(e.achieved_goal), "achieved_goal", "achieved_goal_out_of_box", detail));
  SSC_REJECT_IF(InBox(s.goal_box, AsSpan(e.desired_goal), "desired_goal", "desired_goal_out_of_box", detail));
  // Env::ConditioningObservation: the first observation resized, each value in [0, 1]; the
  // slack absorbs the resize's float rounding.
  for (float c : AsSpan(e.conditioning)) {
    if (c < -1e-3f || c > 1.f + 1e-3f) {
      SetDetail(detail, fmt::format("conditioning value {} outside [0, 1]", c));
      return "conditioning_out_of_range";
    }
  }
  SSC_REJECT_IF(Version(e.setter_version, -1, "setter_version", detail));
  SSC_REJECT_IF(Version(e.solver_version, -1, "solver_version", detail));
  if (e.episode_length == 0 || (s.max_episode_length > 0 && e.episode_length > uint32_t(s.max_episode_length))) {
    SetDetail(detail, fmt::format("episode of {} steps (the step limit is {})", e.episode_length, s.max_episode_length));
    return "bad_episode_length";
  }
  return Ordered(last_sequence_, e.actor_id, e.run_id, e.sequence, /*commit=*/true, detail);
}

bool EpisodeValidator::Accept(const EpisodeResult& e) {
  std::string detail;
  return CountIfRejected(*counters_, kEpisodeResultTopic, Check(e, &detail), detail);
}

// ---------------------------------------------------------------- Parameters

ParametersValidator::ParametersValidator(uint64_t expected_layout_hash, size_t expected_size,
                                         std::shared_ptr<RejectCounters> counters, std::string expected_model)
    : expected_hash_(expected_layout_hash),
      expected_size_(expected_size),
      counters_(std::move(counters)),
      expected_model_(std::move(expected_model)) {}

std::string_view ParametersValidator::Check(const Parameters& p, std::string* detail) {
  SSC_REJECT_IF(Schema(p.schema, detail));
  if (expected_hash_ != 0 && p.layout_hash != expected_hash_) {
    SetDetail(detail, fmt::format("layout hash {:016x} of model '{}', expected {:016x}", p.layout_hash,
                                  p.model ? p.model : "", expected_hash_));
    return "layout_mismatch";
  }
  if (p.model == nullptr) {
    SetDetail(detail, "model name is null");
    return "missing_field";
  }
  if (!expected_model_.empty() && expected_model_ != p.model) {
    SetDetail(detail, ModelDifference(p.model, expected_model_));
    return "model_mismatch";
  }
  if (expected_size_ != 0) SSC_REJECT_IF(LengthReason(p.blob._length, expected_size_, "blob", detail));
  SSC_REJECT_IF(Finite(AsSpan(p.blob), "blob", detail));
  SSC_REJECT_IF(Version(p.version, 0, "version", detail));
  auto it = last_version_.find(p.learner_run_id);
  if (it != last_version_.end() && p.version <= it->second) {
    SetDetail(detail, fmt::format("learner run {:x}: version {} after {}", p.learner_run_id, p.version, it->second));
    return "old_version";
  }
  Remember(last_version_, p.learner_run_id, p.version);
  return {};
}

bool ParametersValidator::Accept(const Parameters& p) {
  std::string detail;
  return CountIfRejected(*counters_, "parameters", Check(p, &detail), detail);
}

// ---------------------------------------------------------------- Status

StatusValidator::StatusValidator(std::shared_ptr<RejectCounters> counters) : counters_(std::move(counters)) {}

std::string_view StatusValidator::Check(const StatusMessage& s, std::string* detail) {
  SSC_REJECT_IF(Schema(s.schema, detail));
  if (!s.role || !s.host || !s.counters_json || !s.last_error) {
    SetDetail(detail, "a string field is null");
    return "missing_field";
  }
  if (!std::isfinite(s.uptime_s)) {
    SetDetail(detail, "uptime is not finite");
    return "non_finite";
  }
  if (s.uptime_s < 0) {
    SetDetail(detail, fmt::format("uptime {} s is negative", s.uptime_s));
    return "bad_value";
  }
  return {};
}

bool StatusValidator::Accept(const StatusMessage& s) {
  std::string detail;
  return CountIfRejected(*counters_, kStatusTopic, Check(s, &detail), detail);
}

}  // namespace ssc::dds
