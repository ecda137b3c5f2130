// Timestamp: a point in time as signed 64-bit nanoseconds.
//
// Inside OmniMapper all times are int64 nanoseconds (no rounding drift when
// comparing stamps as map keys); files use seconds where the format says so,
// converted at the edge with fromSeconds()/toSeconds().
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>

namespace omnimapper::core {

class Timestamp {
 public:
  constexpr Timestamp() = default;
  constexpr explicit Timestamp(std::int64_t nanoseconds) : ns_(nanoseconds) {}

  static constexpr Timestamp fromNanoseconds(std::int64_t ns) { return Timestamp(ns); }
  /// Rounds to the nearest nanosecond. Seconds are stored as doubles in most
  /// dataset files; a double has ~16 significant digits, so Unix times keep
  /// sub-microsecond resolution.
  static Timestamp fromSeconds(double seconds) {
    return Timestamp(static_cast<std::int64_t>(std::llround(seconds * 1e9)));
  }
  constexpr std::int64_t nanoseconds() const { return ns_; }
  constexpr double toSeconds() const { return static_cast<double>(ns_) * 1e-9; }
  /// Seconds with nine decimals, e.g. "1305031102.175304000".
  std::string toString() const;

  constexpr bool operator==(Timestamp o) const { return ns_ == o.ns_; }
  constexpr bool operator!=(Timestamp o) const { return ns_ != o.ns_; }
  constexpr bool operator<(Timestamp o) const { return ns_ < o.ns_; }
  constexpr bool operator<=(Timestamp o) const { return ns_ <= o.ns_; }
  constexpr bool operator>(Timestamp o) const { return ns_ > o.ns_; }
  constexpr bool operator>=(Timestamp o) const { return ns_ >= o.ns_; }

 private:
  std::int64_t ns_ = 0;
};

/// Duration in nanoseconds between two timestamps (b - a).
constexpr std::int64_t nanosecondsBetween(Timestamp a, Timestamp b) {
  return b.nanoseconds() - a.nanoseconds();
}
/// Duration in seconds between two timestamps (b - a).
constexpr double secondsBetween(Timestamp a, Timestamp b) {
  return static_cast<double>(b.nanoseconds() - a.nanoseconds()) * 1e-9;
}

}  // namespace omnimapper::core

template <>
struct std::hash<omnimapper::core::Timestamp> {
  std::size_t operator()(omnimapper::core::Timestamp t) const noexcept {
    return std::hash<std::int64_t>()(t.nanoseconds());
  }
};
