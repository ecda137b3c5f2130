// Tests of omnimapper/core/base/timestamp.h: nanosecond storage, seconds round
// trips, differences, printing, ordering and hash.
#include "omnimapper/core/base/timestamp.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <unordered_set>

namespace omnimapper::core {
namespace {

TEST(TimestampTest, Nanoseconds) {
  constexpr Timestamp t(1234567890123456789LL);
  static_assert(t.nanoseconds() == 1234567890123456789LL, "constexpr");
  EXPECT_EQ(Timestamp::fromNanoseconds(-5).nanoseconds(), -5);
  EXPECT_EQ(Timestamp().nanoseconds(), 0);
  EXPECT_EQ(nanosecondsBetween(Timestamp(100), Timestamp(350)), 250);
  EXPECT_EQ(nanosecondsBetween(Timestamp(350), Timestamp(100)), -250);
  EXPECT_DOUBLE_EQ(secondsBetween(Timestamp(0), Timestamp(1500000000)), 1.5);
  // The difference of two Unix times is exact in ns, even where the absolute
  // seconds as a double would not be.
  EXPECT_EQ(nanosecondsBetween(Timestamp(1305031102175304001LL), Timestamp(1305031102175304002LL)),
            1);
  EXPECT_DOUBLE_EQ(
      secondsBetween(Timestamp(1305031102175304001LL), Timestamp(1305031102175304002LL)), 1e-9);
}

TEST(TimestampTest, SecondsRoundTrip) {
  EXPECT_EQ(Timestamp::fromSeconds(1.5).nanoseconds(), 1500000000);
  EXPECT_EQ(Timestamp::fromSeconds(-1.5).nanoseconds(), -1500000000);
  EXPECT_EQ(Timestamp::fromSeconds(0.0).nanoseconds(), 0);
  EXPECT_EQ(Timestamp::fromSeconds(0.1).nanoseconds(), 100000000);
  EXPECT_EQ(Timestamp::fromSeconds(1e-9).nanoseconds(), 1);
  // Rounds to the nearest nanosecond, not towards zero.
  EXPECT_EQ(Timestamp::fromSeconds(0.4e-9).nanoseconds(), 0);
  EXPECT_EQ(Timestamp::fromSeconds(0.6e-9).nanoseconds(), 1);
  EXPECT_EQ(Timestamp::fromSeconds(-0.6e-9).nanoseconds(), -1);
  // Exact round trips while a double holds the nanoseconds (|t| < ~1e6 s).
  for (std::int64_t ns :
       {std::int64_t{0}, std::int64_t{1}, std::int64_t{-1}, std::int64_t{999999999},
        std::int64_t{123456789012345}, std::int64_t{-987654321098765}}) {
    EXPECT_EQ(Timestamp::fromSeconds(Timestamp(ns).toSeconds()).nanoseconds(), ns) << ns;
  }
  // Unix times (~1.3e9 s): a double keeps ~0.24 us, the round trip is within that.
  const std::int64_t unix_ns = 1305031102175304000LL;
  const double unix_s = 1305031102.175304;
  EXPECT_NEAR(static_cast<double>(Timestamp::fromSeconds(unix_s).nanoseconds() - unix_ns), 0.0,
              256.0);
  EXPECT_NEAR(Timestamp(unix_ns).toSeconds(), unix_s, 1e-6);
  EXPECT_NEAR(static_cast<double>(
                  Timestamp::fromSeconds(Timestamp(unix_ns).toSeconds()).nanoseconds() - unix_ns),
              0.0, 256.0);
}

TEST(TimestampTest, ToStringHasNineDecimals) {
  EXPECT_EQ(Timestamp(1305031102175304000LL).toString(), "1305031102.175304000");
  EXPECT_EQ(Timestamp(1305031102175304001LL).toString(), "1305031102.175304001");
  EXPECT_EQ(Timestamp(0).toString(), "0.000000000");
  EXPECT_EQ(Timestamp(1).toString(), "0.000000001");
  EXPECT_EQ(Timestamp(1500000000).toString(), "1.500000000");
  EXPECT_EQ(Timestamp(-1500000000).toString(), "-1.500000000");
  EXPECT_EQ(Timestamp(-500000000).toString(), "-0.500000000");
  EXPECT_EQ(Timestamp(-1).toString(), "-0.000000001");
}

TEST(TimestampTest, OrderingAndHash) {
  const Timestamp a(10), b(20);
  EXPECT_TRUE(a < b);
  EXPECT_TRUE(a <= b);
  EXPECT_TRUE(b > a);
  EXPECT_TRUE(b >= a);
  EXPECT_TRUE(a <= Timestamp(10));
  EXPECT_TRUE(a >= Timestamp(10));
  EXPECT_FALSE(a < Timestamp(10));
  EXPECT_EQ(a, Timestamp(10));
  EXPECT_NE(a, b);
  std::unordered_set<Timestamp> set{a, b, Timestamp(10)};
  EXPECT_EQ(set.size(), 2u);
  EXPECT_EQ(set.count(Timestamp(20)), 1u);
}

}  // namespace
}  // namespace omnimapper::core
