// Field splitting and trimming shared by every text reader (csv_log, kaist,
// tum_rgbd, the plugin parameter lists, ...): one implementation of each rule.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace omnimapper::io {

/// `s` without leading and trailing blanks, tabs and carriage returns.
std::string trimBlanks(std::string_view s);
/// The comma-separated fields of `line`, each trimmed; an empty line is one
/// empty field, "a,,b" has an empty middle field.
std::vector<std::string> splitCommaFields(std::string_view line);
/// A comma-separated list ("a, b,c" -> {"a", "b", "c"}): items trimmed, empty
/// items dropped (so "" is the empty list).
std::vector<std::string> splitList(std::string_view text);
/// The blank-separated tokens of `line` (spaces, tabs, '\r', '\v', '\f'; runs
/// count as one separator); a blank line has none.
std::vector<std::string> splitBlankFields(std::string_view line);
/// `names` joined with `separator` ("a, b, c").
std::string joinNames(const std::vector<std::string>& names, const char* separator = ", ");

}  // namespace omnimapper::io
