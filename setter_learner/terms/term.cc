#include "setter_learner/terms/term.h"

#include <cmath>

#include "common/base/registry.h"

namespace ssc::setter {

using Registry = NamedRegistry<SetterTermRegistration>;

TermOptionsSet::TermOptionsSet() {
  for (const std::string& name : SetterTermNames()) items_.emplace(name, FindSetterTerm(name)->defaults());
}

TermOptionsSet::TermOptionsSet(const TermOptionsSet& other) {
  for (const auto& [name, o] : other.items_) items_.emplace(name, o->Clone());
}

TermOptionsSet& TermOptionsSet::operator=(const TermOptionsSet& other) {
  if (this != &other) {
    TermOptionsSet copy(other);
    items_ = std::move(copy.items_);
  }
  return *this;
}

TermOptions& TermOptionsSet::At(std::string_view name) {
  auto it = items_.find(name);
  SSC_CHECK_MSG(it != items_.end(), "no setter term '" + std::string(name) + "' is registered");
  return *it->second;
}

const TermOptions& TermOptionsSet::At(std::string_view name) const {
  auto it = items_.find(name);
  SSC_CHECK_MSG(it != items_.end(), "no setter term '" + std::string(name) + "' is registered");
  return *it->second;
}

void TermOptionsSet::Set(const std::string& name, std::unique_ptr<TermOptions> options) {
  SSC_CHECK_MSG(items_.contains(name), "no setter term '" + name + "' is registered");
  items_[name] = std::move(options);
}

void RegisterSetterTerm(SetterTermRegistration registration) {
  const std::string name = registration.name;
  SSC_CHECK_MSG(Registry::Get().Add(std::move(registration)), "setter term '" + name + "' registered twice");
}

const SetterTermRegistration* FindSetterTerm(std::string_view name) { return Registry::Get().Find(std::string(name)); }

std::vector<std::string> SetterTermNames() { return Registry::Get().Names(); }

nn::Tensor SelectRows(nn::Tensor x, std::span<const int> rows) {
  if (static_cast<int64_t>(rows.size()) == x.dim(0)) {
    bool identity = true;
    for (size_t i = 0; i < rows.size(); ++i) identity = identity && rows[i] == static_cast<int>(i);
    if (identity) return x;
  }
  std::vector<nn::Tensor> parts;
  for (size_t i = 0; i < rows.size();) {
    size_t j = i + 1;
    while (j < rows.size() && rows[j] == rows[j - 1] + 1) ++j;
    parts.push_back(nn::Slice(x, 0, rows[i], static_cast<int64_t>(j - i)));
    i = j;
  }
  return parts.size() == 1 ? parts[0] : nn::Concat(parts, 0);
}

float Logit(float f) { return std::log(f / (1.f - f)); }

}  // namespace ssc::setter
