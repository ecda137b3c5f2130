// "Did you mean" suggestions for misspelt names (config keys, plugin types);
// private to src/io.
#pragma once

#include <string>
#include <vector>

namespace omnimapper::io::detail {

/// Levenshtein distance (the candidate sets are tiny; O(n m) is fine).
std::size_t editDistance(const std::string& a, const std::string& b);

/// The candidate closest to `word` when it is close enough to be a likely
/// typo (distance <= max(2, |word| / 3)); empty otherwise.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

/// "; did you mean 'x'?" or "" when nothing is close.
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

/// "a, b, c".
std::string joinNames(const std::vector<std::string>& names, const char* separator = ", ");

}  // namespace omnimapper::io::detail
