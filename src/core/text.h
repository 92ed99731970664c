// Small text helpers: ASCII only, locale-free.
#pragma once

#include <cstddef>
#include <string>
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

// A text cell of a CSV output (RFC 4180): quoted, with quotes doubled, when it holds a comma, a
// quote or a line break, or when `always`. A cell that a spreadsheet would read as a formula (it
// starts with '=', '+', '-' or '@', or with a tab or carriage return) is neutralised as
// spreadsheet exports do: a leading apostrophe, and quoted ("=HYPERLINK(...)" is written
// "'=HYPERLINK(...)"). Only for text taken from files (joint and file names); numbers are
// written as numbers.
inline std::string CsvText(std::string_view v, bool always = false) {
  const bool formula = !v.empty() && (v.front() == '=' || v.front() == '+' || v.front() == '-' ||
                                      v.front() == '@' || v.front() == '\t' || v.front() == '\r');
  if (!always && !formula && v.find_first_of(",\"\r\n") == std::string_view::npos) {
    return std::string(v);
  }
  std::string q = formula ? "\"'" : "\"";
  for (const char c : v) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + '"';
}

}  // namespace mwarp
