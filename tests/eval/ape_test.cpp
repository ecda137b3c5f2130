// Tests of omnimapper/eval/ape.h: zero for identical poses, exactly the known
// offset for a constant translation perturbation, the rotation angle in degrees.
#include "omnimapper/eval/ape.h"

#include <gtest/gtest.h>

#include "synthetic.h"

namespace omnimapper::eval {
namespace {

MatchedPoses matchedAll(const core::Trajectory& gt, const core::Trajectory& est) {
  return matchPoses(gt, est, associate(gt, est));
}

TEST(ApeTest, IdenticalIsExactlyZero) {
  const core::Trajectory gt = testing::integerPath(50);
  const ApeResult r = computeApe(matchedAll(gt, gt));
  EXPECT_EQ(r.translation.count, 50u);
  EXPECT_EQ(r.translation.rmse, 0.0);
  EXPECT_EQ(r.translation.max, 0.0);
  EXPECT_EQ(r.rotation_deg.rmse, 0.0);
  EXPECT_EQ(r.rotation_deg.max, 0.0);
}

TEST(ApeTest, ConstantOffsetIsExact) {
  const core::Trajectory gt = testing::integerPath(40);
  // |(0.5, 1, 1)| = 1.5, and every difference is exact in binary floating point.
  const core::Trajectory est = testing::translated(gt, Eigen::Vector3d(0.5, 1.0, 1.0));
  const ApeResult r = computeApe(matchedAll(gt, est));
  EXPECT_EQ(r.translation.rmse, 1.5);
  EXPECT_EQ(r.translation.mean, 1.5);
  EXPECT_EQ(r.translation.median, 1.5);
  EXPECT_EQ(r.translation.min, 1.5);
  EXPECT_EQ(r.translation.max, 1.5);
  EXPECT_EQ(r.translation.std, 0.0);
  EXPECT_EQ(r.translation.sse, 40 * 2.25);
  // The rotations went through Pose3's normalising constructor again: equal up to rounding.
  EXPECT_LT(r.rotation_deg.max, 1e-12);
  ASSERT_EQ(r.stamps.size(), 40u);
  EXPECT_EQ(r.stamps[3], gt.stamp(3));
}

TEST(ApeTest, RotationErrorInDegrees) {
  MatchedPoses m;
  m.stamps = {core::Timestamp(0)};
  m.gt = {core::Pose3()};
  m.est = {core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX())),
                       Eigen::Vector3d::Zero())};
  const ApeResult r = computeApe(m);
  EXPECT_NEAR(r.rotation_deg.rmse, 0.1 * 180.0 / M_PI, 1e-12);
  EXPECT_EQ(r.translation.rmse, 0.0);
}

}  // namespace
}  // namespace omnimapper::eval
