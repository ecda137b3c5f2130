#include "omnimapper/core/base/suggest.h"

#include <algorithm>

#include "omnimapper/core/base/enum_names.h"

namespace omnimapper::core {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string* best = nullptr;
  std::size_t best_d = 0;
  for (const std::string& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (best == nullptr || d < best_d) {
      best = &c;
      best_d = d;
    }
  }
  if (best == nullptr || best_d > std::max<std::size_t>(2, word.size() / 3)) return {};
  return *best;
}

Status unknownNameError(const std::string& what, const std::string& text,
                        const std::vector<std::string>& known) {
  std::string message = "unknown " + what + " '" + text + "'; known: ";
  for (std::size_t i = 0; i < known.size(); ++i) message += (i ? ", " : "") + known[i];
  if (const std::string hint = closestMatch(text, known); !hint.empty()) {
    message += " (did you mean '" + hint + "'?)";
  }
  return Status::Error(message);
}

}  // namespace omnimapper::core
