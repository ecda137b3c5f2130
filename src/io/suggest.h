// "Did you mean" suggestions for misspelt names (config keys, plugin types);
// private to src/io.
#pragma once

#include <string>
#include <vector>

#include "omnimapper/core/base/suggest.h"
#include "omnimapper/io/text_fields.h"

namespace omnimapper::io::detail {

using core::closestMatch;
using core::editDistance;

/// "; did you mean 'x'?" or "" when nothing is close.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

using io::joinNames;  // text_fields.h

}  // namespace omnimapper::io::detail
