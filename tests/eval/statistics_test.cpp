// Tests of omnimapper/eval/statistics.h against hand-computed values (evo's
// definitions: population std, median of an even count averages the middle two).
#include "omnimapper/eval/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omnimapper::eval {
namespace {

TEST(StatisticsTest, EvenCount) {
  const ErrorStats s = computeStats({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.sse, 30.0);
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // population, not sample (sqrt(5/3))
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
}

TEST(StatisticsTest, OddCountAndSingleValue) {
  const ErrorStats s = computeStats({5.0, 1.0, 9.0});
  EXPECT_DOUBLE_EQ(s.median, 5.0);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  const ErrorStats one = computeStats({0.25});
  EXPECT_EQ(one.rmse, 0.25);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.median, 0.25);
}

TEST(StatisticsTest, EmptyIsAllZero) {
  const ErrorStats s = computeStats({});
  EXPECT_EQ(s.count, 0u);
  EXPECT_EQ(s.rmse, 0.0);
  EXPECT_EQ(s.max, 0.0);
}

TEST(StatisticsTest, ConstantErrorsAreExact) {
  const ErrorStats s = computeStats(std::vector<double>(1000, 1.5));
  EXPECT_EQ(s.rmse, 1.5);
  EXPECT_EQ(s.mean, 1.5);
  EXPECT_EQ(s.median, 1.5);
  EXPECT_EQ(s.std, 0.0);
  EXPECT_EQ(s.sse, 2250.0);
}

TEST(StatisticsTest, PercentileInterpolatesBetweenOrderStatistics) {
  EXPECT_EQ(percentile({}, 0.5), 0.0);
  EXPECT_EQ(percentile({4.0}, 0.95), 4.0);
  // Sorted 1 2 3 4: the median sits halfway between 2 and 3, p95 at 2.85 of 3 steps.
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.95), 3.85);
  EXPECT_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 1.0), 4.0);
  EXPECT_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.0), 1.0);
}

}  // namespace
}  // namespace omnimapper::eval
