// "Did you mean" suggestions for misspelt names (config keys, plugin types);
// private to src/io.
#pragma once

#include <string>
#include <vector>

#include "omnimapper/core/base/suggest.h"

namespace omnimapper::io::detail {

using core::closestMatch;
using core::editDistance;

/// "; did you mean 'x'?" or "" when nothing is close.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names, const char* separator = ", ");

}  // namespace omnimapper::io::detail
