// Comparing two space-separated "key=value" descriptions word by word (a model's or a
// checkpoint's fixed constants), to name what differs in one line.
#pragma once

#include <algorithm>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

namespace ssc {

inline std::vector<std::string_view> SplitWords(std::string_view s) {
  std::vector<std::string_view> out;
  size_t i = 0;
  while (i < s.size()) {
    const size_t j = std::min(s.find(' ', i), s.size());
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j + 1;
  }
  return out;
}

// The first word where `a` and `b` differ, each side "(nothing)" past its end; nullopt when
// they hold the same words (they may still differ in spacing).
inline std::optional<std::pair<std::string_view, std::string_view>> FirstDifferentWord(std::string_view a,
                                                                                       std::string_view b) {
  const std::vector<std::string_view> wa = SplitWords(a), wb = SplitWords(b);
  for (size_t i = 0; i < std::max(wa.size(), wb.size()); ++i) {
    const std::string_view x = i < wa.size() ? wa[i] : "(nothing)", y = i < wb.size() ? wb[i] : "(nothing)";
    if (x != y) return std::pair(x, y);
  }
  return std::nullopt;
}

}  // namespace ssc
