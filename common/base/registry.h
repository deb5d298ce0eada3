// A registry of named things (environments, goal sources, ...), filled by self-registration:
// each registrable thing holds a registrar object at namespace scope in its own source file,
// whose constructor adds it here during static initialisation (OpenSpiel's game registry).
//
// One registry per registration type, a function-local static, so registrars in other
// translation units may run in any order during static initialisation. A static library
// holding registrars must be linked whole (see env/CMakeLists.txt): nothing references a
// registrar by symbol, so a plain archive link would drop it.
#pragma once

#include <map>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace ssc {

// Registration: any type with a std::string `name` member, its key.
template <class Registration>
class NamedRegistry {
 public:
  static NamedRegistry& Get() {
    static NamedRegistry r;
    return r;
  }
  // False (nothing added) if the name is taken.
  bool Add(Registration registration) {
    std::lock_guard<std::mutex> lock(mu_);
    std::string name = registration.name;
    return items_.emplace(std::move(name), std::move(registration)).second;
  }
  // nullptr if unknown. Registrations are never removed, so the pointer stays valid.
  const Registration* Find(const std::string& name) const {
    std::lock_guard<std::mutex> lock(mu_);
    auto it = items_.find(name);
    return it == items_.end() ? nullptr : &it->second;
  }
  // Sorted.
  std::vector<std::string> Names() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::string> names;
    for (const auto& [name, reg] : items_) names.push_back(name);
    return names;
  }

 private:
  mutable std::mutex mu_;
  std::map<std::string, Registration> items_;
};

// "a, b, c": the registered names in an error message.
inline std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) {
    if (!out.empty()) out += ", ";
    out += n;
  }
  return out;
}

}  // namespace ssc
