#include "omnimapper/core/graph/key.h"

#include <cctype>

namespace omnimapper::core {

std::optional<Key> Key::parse(const std::string& text) {
  if (text.size() < 2 || !std::isalpha(static_cast<unsigned char>(text[0]))) return std::nullopt;
  std::uint64_t index = 0;
  for (std::size_t i = 1; i < text.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return std::nullopt;
    const std::uint64_t digit = static_cast<std::uint64_t>(text[i] - '0');
    if (index > (kMaxIndex - digit) / 10) return std::nullopt;  // would overflow 56 bits
    index = index * 10 + digit;
  }
  return Key(text[0], index);
}

std::string Key::toString() const { return std::string(1, chr()) + std::to_string(index()); }

std::ostream& operator<<(std::ostream& os, Key key) { return os << key.toString(); }

}  // namespace omnimapper::core
