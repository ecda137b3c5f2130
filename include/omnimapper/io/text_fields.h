// Field splitting shared by the text-log readers (csv_log, kaist, ...).
#pragma once

#include <string>
#include <vector>

namespace omnimapper::io {

/// `s` without leading and trailing blanks, tabs and carriage returns.
std::string trimBlanks(const std::string& s);
/// The comma-separated fields of `line`, each trimmed; an empty line is one
/// empty field, "a,,b" has an empty middle field.
std::vector<std::string> splitCommaFields(const std::string& line);

}  // namespace omnimapper::io
