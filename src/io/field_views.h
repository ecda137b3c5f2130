// Blank-separated fields as views into their line (private to src/io). The
// line-oriented readers (trajectory files, graph files, CARMEN logs) split
// every line with it, so they agree on what a blank is: the set
// core::splitBlankFields uses (space, tab, '\r', '\v', '\f').
#pragma once

#include <string_view>
#include <vector>

#include "omnimapper/core/base/text_fields.h"

namespace omnimapper::io::detail {

/// Appends the blank-separated tokens of `line` to `out` (views into `line`;
/// runs of blanks count as one separator). Appending lets a caller reuse one
/// vector's storage line after line.
inline void appendBlankFields(std::string_view line, std::vector<std::string_view>* out) {
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && core::detail::isFieldBlank(line[i])) ++i;
    const std::size_t b = i;
    while (i < line.size() && !core::detail::isFieldBlank(line[i])) ++i;
    if (i > b) out->push_back(line.substr(b, i - b));
  }
}

/// The blank-separated tokens of `line`, as views into it.
inline std::vector<std::string_view> blankFieldViews(std::string_view line) {
  std::vector<std::string_view> out;
  appendBlankFields(line, &out);
  return out;
}

}  // namespace omnimapper::io::detail
