// "Did you mean" support for misspelt names (config keys, plugin parameters,
// plugin types): one implementation shared by the core and the YAML layer.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace omnimapper::core {

/// Levenshtein distance (the candidate sets are tiny; O(n m) is fine).
std::size_t editDistance(const std::string& a, const std::string& b);

/// The candidate closest to `word` when it is close enough to be a likely
/// typo (distance <= max(2, |word| / 3)); empty otherwise.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace omnimapper::core
