// Key: a variable's name in the factor graph, a symbol of one character and
// an index, printed "x42", "l7", "v3". Conventions used by OmniMapper:
// 'x' poses, 'l' landmarks, 'v' velocities, 'b' IMU biases.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <ostream>
#include <string>

namespace omnimapper::core {

class Key {
 public:
  static constexpr int kIndexBits = 56;
  static constexpr std::uint64_t kMaxIndex = (std::uint64_t{1} << kIndexBits) - 1;

  constexpr Key() = default;
  /// Symbol `chr` with `index` (< 2^56).
  constexpr Key(char chr, std::uint64_t index)
      : raw_((static_cast<std::uint64_t>(static_cast<unsigned char>(chr)) << kIndexBits) |
             (index & kMaxIndex)) {}
  static constexpr Key fromRaw(std::uint64_t raw) {
    Key k;
    k.raw_ = raw;
    return k;
  }
  /// Parses "x42"; nullopt when the text is not a letter followed by digits.
  static std::optional<Key> parse(const std::string& text);

  constexpr char chr() const { return static_cast<char>(raw_ >> kIndexBits); }
  constexpr std::uint64_t index() const { return raw_ & kMaxIndex; }
  constexpr std::uint64_t raw() const { return raw_; }
  std::string toString() const;

  constexpr bool operator==(Key o) const { return raw_ == o.raw_; }
  constexpr bool operator!=(Key o) const { return raw_ != o.raw_; }
  constexpr bool operator<(Key o) const { return raw_ < o.raw_; }

 private:
  std::uint64_t raw_ = 0;
};

std::ostream& operator<<(std::ostream& os, Key key);

/// Shorthands: X(3) is pose x3, L(7) landmark l7, V(1) velocity v1, B(1) bias b1.
constexpr Key X(std::uint64_t i) { return Key('x', i); }
constexpr Key L(std::uint64_t i) { return Key('l', i); }
constexpr Key V(std::uint64_t i) { return Key('v', i); }
constexpr Key B(std::uint64_t i) { return Key('b', i); }

}  // namespace omnimapper::core

template <>
struct std::hash<omnimapper::core::Key> {
  std::size_t operator()(omnimapper::core::Key k) const noexcept {
    // splitmix64 finaliser: symbols differ only in the top byte, which a
    // plain identity hash would put in the same buckets.
    std::uint64_t z = k.raw() + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return static_cast<std::size_t>(z ^ (z >> 31));
  }
};
