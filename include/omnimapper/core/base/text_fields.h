// Field splitting and trimming shared by every text reader (csv_log, kaist,
// tum_rgbd, the plugin parameter lists, ...): one implementation of each rule.
// Header-only and in the core (the lowest layer), so the core's parameter
// lists, io's readers and plugins all use this one copy.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace omnimapper::core {

namespace detail {
inline bool isFieldBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f';
}
}  // namespace detail

/// `s` without leading and trailing blanks, tabs and carriage returns.
inline std::string trimBlanks(std::string_view s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return std::string(s.substr(b, e - b + 1));
}

/// The comma-separated fields of `line`, each trimmed; an empty line is one
/// empty field, "a,,b" has an empty middle field.
inline std::vector<std::string> splitCommaFields(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trimBlanks(line.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

/// A comma-separated list ("a, b,c" -> {"a", "b", "c"}): items trimmed, empty
/// items dropped (so "" is the empty list).
inline std::vector<std::string> splitList(std::string_view text) {
  std::vector<std::string> out;
  for (std::string& item : splitCommaFields(text)) {
    if (!item.empty()) out.push_back(std::move(item));
  }
  return out;
}

/// The blank-separated tokens of `line` (spaces, tabs, '\r', '\v', '\f'; runs
/// count as one separator); a blank line has none.
inline std::vector<std::string> splitBlankFields(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && detail::isFieldBlank(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !detail::isFieldBlank(line[i])) ++i;
    if (i > b) out.emplace_back(line.substr(b, i - b));
  }
  return out;
}

/// `names` joined with `separator` ("a, b, c").
inline std::string joinNames(const std::vector<std::string>& names, const char* separator = ", ") {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += separator;
    out += names[i];
  }
  return out;
}

}  // namespace omnimapper::core
