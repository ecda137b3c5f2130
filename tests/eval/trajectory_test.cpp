// Tests of omnimapper/core/data/trajectory.h: the strict time order, lookups by
// exact / nearest stamp, interpolation, path length and transformation.
#include "omnimapper/core/data/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>

namespace omnimapper::core {
namespace {

Pose3 poseAt(double x, double yaw = 0.0) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(x, 0.0, 0.0));
}

Trajectory line(int n) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    EXPECT_TRUE(t.append(Timestamp::fromSeconds(i), poseAt(i, 0.1 * i)).ok());
  }
  return t;
}

TEST(TrajectoryTest, AppendKeepsStrictOrder) {
  Trajectory t;
  EXPECT_TRUE(t.empty());
  EXPECT_TRUE(t.append(Timestamp(10), Pose3()).ok());
  EXPECT_TRUE(t.append(Timestamp(20), Pose3()).ok());
  const Status dup = t.append(Timestamp(20), Pose3());
  EXPECT_FALSE(dup.ok());
  EXPECT_NE(dup.message().find("not after"), std::string::npos);
  EXPECT_FALSE(t.append(Timestamp(15), Pose3()).ok());
  EXPECT_EQ(t.size(), 2u);
  EXPECT_EQ(t.startTime(), Timestamp(10));
  EXPECT_EQ(t.endTime(), Timestamp(20));
}

TEST(TrajectoryTest, FromPosesNamesTheOffendingIndex) {
  auto ok = Trajectory::fromPoses({{Timestamp(1), Pose3()}, {Timestamp(2), Pose3()}});
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(ok->size(), 2u);
  auto bad = Trajectory::fromPoses(
      {{Timestamp(1), Pose3()}, {Timestamp(3), Pose3()}, {Timestamp(2), Pose3()}});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("pose 2"), std::string::npos) << bad.error();
}

TEST(TrajectoryTest, FindAndNearest) {
  const Trajectory t = line(5);  // stamps 0..4 s
  EXPECT_EQ(t.find(Timestamp::fromSeconds(3)), std::optional<std::size_t>(3));
  EXPECT_FALSE(t.find(Timestamp::fromSeconds(2.5)).has_value());
  const std::int64_t ms = 1000000;
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(2.004), 10 * ms), std::optional<std::size_t>(2));
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(2.996), 10 * ms), std::optional<std::size_t>(3));
  EXPECT_FALSE(t.nearest(Timestamp::fromSeconds(2.5), 10 * ms).has_value());
  // Exactly at the tolerance is accepted; a tie goes to the earlier pose.
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(2.01), 10 * ms), std::optional<std::size_t>(2));
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(2.5), 500 * ms), std::optional<std::size_t>(2));
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(-0.005), 10 * ms), std::optional<std::size_t>(0));
  EXPECT_EQ(t.nearest(Timestamp::fromSeconds(4.005), 10 * ms), std::optional<std::size_t>(4));
  EXPECT_FALSE(Trajectory().nearest(Timestamp(0), 10 * ms).has_value());
}

TEST(TrajectoryTest, InterpolatesInsideOnly) {
  const Trajectory t = line(3);
  auto at = t.interpolate(Timestamp::fromSeconds(1));
  ASSERT_TRUE(at.has_value());
  EXPECT_TRUE(at->isApprox(t.pose(1), 0.0));
  auto mid = t.interpolate(Timestamp::fromSeconds(1.5));
  ASSERT_TRUE(mid.has_value());
  EXPECT_TRUE(mid->isApprox(interpolate(t.pose(1), t.pose(2), 0.5), 1e-12));
  EXPECT_NEAR(mid->translation().x(), 1.5, 1e-3);
  EXPECT_FALSE(t.interpolate(Timestamp::fromSeconds(-0.1)).has_value());
  EXPECT_FALSE(t.interpolate(Timestamp::fromSeconds(2.1)).has_value());
  EXPECT_TRUE(t.interpolate(Timestamp::fromSeconds(2)).has_value());
}

TEST(TrajectoryTest, LengthAndTransform) {
  const Trajectory t = line(4);
  const std::vector<double> d = t.cumulativeDistances();
  ASSERT_EQ(d.size(), 4u);
  EXPECT_DOUBLE_EQ(d[0], 0.0);
  EXPECT_DOUBLE_EQ(d[3], 3.0);
  EXPECT_DOUBLE_EQ(t.length(), 3.0);
  const Pose3 T(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                Eigen::Vector3d(1, 2, 3));
  const Trajectory moved = t.transformed(T);
  ASSERT_EQ(moved.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(moved.stamp(i), t.stamp(i));
    EXPECT_TRUE(moved.pose(i).isApprox(T * t.pose(i), 1e-12));
  }
  EXPECT_NEAR(moved.length(), 3.0, 1e-12);
}

}  // namespace
}  // namespace omnimapper::core
