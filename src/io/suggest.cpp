#include "suggest.h"

#include <algorithm>

#include "omnimapper/io/text_fields.h"

namespace omnimapper::io::detail {

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string m = closestMatch(word, candidates);
  return m.empty() ? std::string() : "; did you mean '" + m + "'?";
}

}  // namespace omnimapper::io::detail
