// What a setter-learner step reports: one list of named scalars ("judge.loss",
// "setter_loss.validity", "support_outside", ...), so a learner feeds them into one map of
// meters by name. A quantity that does not exist this step (a loss switched off, no achieved
// goal in the batch) is absent, not zero.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace ssc::setter {

struct NamedScalar {
  std::string name;
  double value = 0;
};

class NamedScalars {
 public:
  void Add(std::string name, double value) { values_.push_back({std::move(name), value}); }
  void Append(const NamedScalars& other) { values_.insert(values_.end(), other.values_.begin(), other.values_.end()); }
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

}  // namespace ssc::setter
