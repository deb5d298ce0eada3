// Small accumulators for the progress reports and metrics of actors and learners: rates,
// min/mean/max (policy lag), success counts by goal source, and Meters, the named map of
// min/mean/max a learner's report is built from.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <map>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "common/base/json.h"

namespace ssc {

// min / mean / max of the values added since the last Reset.
class MinMeanMax {
 public:
  void Add(double v) {
    min_ = std::min(min_, v);
    max_ = std::max(max_, v);
    sum_ += v;
    ++count_;
  }
  void Reset() { *this = MinMeanMax(); }
  int64_t count() const { return count_; }
  double min() const { return count_ ? min_ : 0.0; }
  double max() const { return count_ ? max_ : 0.0; }
  double mean() const { return count_ ? sum_ / static_cast<double>(count_) : 0.0; }
  // {"min":..,"mean":..,"max":..} (all 0 when empty).
  JsonObject Json() const { return JsonObject().Add("min", min()).Add("mean", mean()).Add("max", max()); }

 private:
  double min_ = std::numeric_limits<double>::infinity();
  double max_ = -std::numeric_limits<double>::infinity();
  double sum_ = 0.0;
  int64_t count_ = 0;
};

// Events per second between two Take() calls, from a running total.
class RateMeter {
 public:
  explicit RateMeter(double now = 0.0) : last_time_(now) {}
  // Rate of `total` since the previous call (0 on a zero interval).
  double Take(int64_t total, double now) {
    const double dt = now - last_time_;
    const double rate = dt > 0.0 ? static_cast<double>(total - last_total_) / dt : 0.0;
    last_total_ = total;
    last_time_ = now;
    return rate;
  }

 private:
  int64_t last_total_ = 0;
  double last_time_ = 0.0;
};

// Episodes, successes and return per category ("oracle", "random", "eval"...).
class EpisodeTally {
 public:
  void Add(const std::string& category, double episode_return, bool success) {
    Entry& e = entries_[category];
    ++e.episodes;
    e.successes += success ? 1 : 0;
    e.return_sum += episode_return;
  }
  void Reset() { entries_.clear(); }
  int64_t episodes(const std::string& category) const {
    auto it = entries_.find(category);
    return it == entries_.end() ? 0 : it->second.episodes;
  }
  // Fraction of successes; -1 when there is no episode of this category.
  double success_rate(const std::string& category) const {
    auto it = entries_.find(category);
    if (it == entries_.end() || it->second.episodes == 0) return -1.0;
    return static_cast<double>(it->second.successes) / static_cast<double>(it->second.episodes);
  }
  // {"<category>":{"episodes":n,"success":x,"return":y}, ...}
  JsonObject Json() const {
    JsonObject o;
    for (const auto& [name, e] : entries_) {
      const double n = static_cast<double>(std::max<int64_t>(e.episodes, 1));
      o.Add(name, JsonObject()
                      .Add("episodes", e.episodes)
                      .Add("success", static_cast<double>(e.successes) / n)
                      .Add("return", e.return_sum / n));
    }
    return o;
  }

 private:
  struct Entry {
    int64_t episodes = 0;
    int64_t successes = 0;
    double return_sum = 0.0;
  };
  std::map<std::string, Entry> entries_;
};

// A list of named scalars, e.g. one training step's statistics ("loss.total", 0.51). A name
// may repeat (one value per trajectory of a batch); a quantity that does not exist this step (a
// loss switched off) is absent, not zero.
struct NamedScalar {
  std::string name;
  double value = 0;
};
class NamedScalars {
 public:
  NamedScalars() = default;
  NamedScalars(std::initializer_list<NamedScalar> values) : values_(values) {}
  void Add(std::string name, double value) { values_.push_back({std::move(name), value}); }
  void Append(const NamedScalars& other) { values_.insert(values_.end(), other.values_.begin(), other.values_.end()); }
  void Reserve(size_t n) { values_.reserve(n); }
  // The last value added under `name`, nullopt if none.
  std::optional<double> Find(std::string_view name) const {
    for (auto it = values_.rbegin(); it != values_.rend(); ++it)
      if (it->name == name) return it->value;
    return std::nullopt;
  }
  bool Has(std::string_view name) const { return Find(name).has_value(); }
  const std::vector<NamedScalar>& values() const { return values_; }
  auto begin() const { return values_.begin(); }
  auto end() const { return values_.end(); }

 private:
  std::vector<NamedScalar> values_;
};

// A named map of MinMeanMax: what a learner accumulates between two reports. Names keep the
// place of their first Declare or Add (so a record's fields come out in a stable order); a
// dotted name nests in Json(): "judge.loss" and "judge.auc" become {"judge":{"loss":..,"auc":..}}.
// A name may not also be a group of others ("judge" beside "judge.loss"): SSC_CHECK.
class Meters {
 public:
  // How an entry shows in Json(): its mean, or MinMeanMax::Json() ({"min","mean","max"}, zeros
  // when empty).
  enum class Show { kMean, kMinMeanMax };
  // The mean Json() writes for an entry without a value since the last Reset: null or 0.
  enum class Empty { kNull, kZero };

  Meters() = default;
  explicit Meters(Empty empty) : empty_(empty) {}

  // Lists `name` in Json() from now on, before its first value and after every Reset.
  void Declare(std::string_view name, Show show = Show::kMean);
  void Add(std::string_view name, double v) { Find(name).meter.Add(v); }
  void Add(const NamedScalars& values) {
    for (const NamedScalar& s : values) Add(s.name, s.value);
  }
  // The mean since the last Reset; 0 when there is none or the name is unknown.
  double Mean(std::string_view name) const { return Get(name).mean(); }
  // The accumulator of `name` (an empty one when the name is unknown).
  const MinMeanMax& Get(std::string_view name) const;
  // Clears every value; the names stay.
  void Reset();
  JsonObject Json() const;
  // Json()'s fields added to `record` (replacing fields of the same name).
  void AddTo(JsonObject& record) const;

 private:
  struct Entry {
    std::string name;
    Show show = Show::kMean;
    MinMeanMax meter;
  };
  Entry& Find(std::string_view name);
  // The fields of every entry under `prefix` ("" or "judge.") into `out`.
  void AddGroup(std::string_view prefix, JsonObject& out) const;

  Empty empty_ = Empty::kNull;
  std::vector<Entry> entries_;                            // in order of first use
  std::map<std::string, size_t, std::less<>> index_;  // name -> entries_ index
};

}  // namespace ssc
