// Small text helpers: ASCII only, locale-free.
#pragma once

#include <cstddef>
#include <string_view>

namespace mwarp {

// Whether `s` ends with `suffix` (lower case ASCII), in any case: REPORT.CSV is a CSV report,
// a.BVH a clip.
inline bool EndsWithNoCase(std::string_view s, std::string_view suffix) {
  if (s.size() < suffix.size()) return false;
  for (std::size_t i = 0; i < suffix.size(); ++i) {
    const char c = s[s.size() - suffix.size() + i];
    if ((c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c) != suffix[i]) return false;
  }
  return true;
}

}  // namespace mwarp
