// rgbd_odometry: projective point-to-plane alignment on depth images rendered
// analytically inside a box room; degenerate views; parameter errors.
#include "omnimapper/plugins/rgbd_odometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>

namespace omnimapper::plugins {
namespace {

using core::Pose3;
using ::testing::HasSubstr;

core::CameraIntrinsics intrinsics() {
  core::CameraIntrinsics k;
  k.fx = 260.0;
  k.fy = 260.0;
  k.cx = 160.0;
  k.cy = 120.0;
  k.width = 320;
  k.height = 240;
  return k;
}

// Depth image (TUM convention: z along the optical axis) of the inside of the
// box [lo, hi], seen from T_world_cam.
core::Image render(const Pose3& T_world_cam, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const core::CameraIntrinsics k = intrinsics();
  core::Image img;
  img.format = core::Image::Format::kDepth32f;
  img.width = k.width;
  img.height = k.height;
  img.depth.assign(static_cast<std::size_t>(k.width) * k.height, 0.0f);
  const Eigen::Matrix3d R = T_world_cam.rotationMatrix();
  const Eigen::Vector3d o = T_world_cam.translation();
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const Eigen::Vector3d d_cam((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      const Eigen::Vector3d d = R * d_cam;
      double t = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d(a)) < 1e-12) continue;
        const double bound = d(a) > 0.0 ? hi(a) : lo(a);
        t = std::min(t, (bound - o(a)) / d(a));
      }
      img.depth[static_cast<std::size_t>(v) * k.width + u] = static_cast<float>(t);  // z = t
    }
  }
  return img;
}

RgbdOdometryOptions options() {
  RgbdOdometryOptions o;
  o.sensors = {"rgbd"};
  o.stride = 2;
  o.max_depth = 10.0;
  return o;
}

// A camera at the centre of a 4 m cube looking into a corner along the
// diagonal, so three walls share the view.
Pose3 cornerView() {
  const Eigen::Matrix3d look = (Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(-0.6155, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  return Pose3(Eigen::Quaterniond(look), Eigen::Vector3d(0.1, -0.1, 0.05));
}

const Eigen::Vector3d kLo(-2.0, -2.0, -2.0), kHi(2.0, 2.0, 2.0);

TEST(RgbdOdometryTest, RecoversAKnownMotionFromIdentity) {
  const RgbdOdometryOptions o = options();
  const Pose3 T0 = cornerView();
  const Pose3 motion =
      Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(3.0 * M_PI / 180.0, Eigen::Vector3d(0.2, 1.0, 0.1).normalized())),
            Eigen::Vector3d(0.04, -0.02, 0.05));
  const Pose3 T1 = T0 * motion;
  const DepthKeyframe ref(render(T0, kLo, kHi), core::Image(), intrinsics(), o);
  const DepthKeyframe src(render(T1, kLo, kHi), core::Image(), intrinsics(), o);
  const DepthAlignment a = ref.align(src, Pose3(), o);
  ASSERT_TRUE(a.ok) << a.failure;
  const Pose3 err = motion.between(a.T_ref_src);
  EXPECT_LT(err.translation().norm(), 0.002);
  EXPECT_LT(err.Log().tail<3>().norm(), 0.1 * M_PI / 180.0);
  EXPECT_FALSE(a.degenerate);
  EXPECT_GT(a.overlap, 0.8);
  // Symmetric positive definite covariance.
  EXPECT_LT((a.covariance - a.covariance.transpose()).norm(), 1e-15);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(a.covariance);
  EXPECT_GT(es.eigenvalues()(0), 0.0);
}

TEST(RgbdOdometryTest, ASingleWallIsDegenerateWithAHugeVarianceAlongIt) {
  const RgbdOdometryOptions o = options();
  // Facing the +x wall from 1 m: only one plane in view.
  const Eigen::Matrix3d face_x =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Pose3 T0(Eigen::Quaterniond(face_x), Eigen::Vector3d(1.0, 0.0, 0.0));
  const Pose3 T1 = T0 * Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.03, 0.0, 0.01));
  const DepthKeyframe ref(render(T0, kLo, kHi), core::Image(), intrinsics(), o);
  const DepthKeyframe src(render(T1, kLo, kHi), core::Image(), intrinsics(), o);
  const DepthAlignment a = ref.align(src, Pose3(), o);
  ASSERT_TRUE(a.ok) << a.failure;
  EXPECT_TRUE(a.degenerate);
  // Along the wall (camera x, y) nothing is observed; across it (z) it is.
  EXPECT_GT(std::sqrt(a.covariance(0, 0)), 1.0);
  EXPECT_GT(std::sqrt(a.covariance(1, 1)), 1.0);
  EXPECT_NEAR(a.T_ref_src.translation().z(), 0.01, 0.002);
}

TEST(RgbdOdometryTest, EmptyDepthIsAFailure) {
  const RgbdOdometryOptions o = options();
  core::Image empty = render(cornerView(), kLo, kHi);
  std::fill(empty.depth.begin(), empty.depth.end(), 0.0f);
  const DepthKeyframe ref(render(cornerView(), kLo, kHi), core::Image(), intrinsics(), o);
  const DepthKeyframe src(empty, core::Image(), intrinsics(), o);
  const DepthAlignment a = ref.align(src, Pose3(), o);
  EXPECT_FALSE(a.ok);
  EXPECT_THAT(a.failure, HasSubstr("valid depth points"));
}

TEST(RgbdOdometryTest, OptionsFromNamesTheKey) {
  core::ParameterMap p("plugins.vo.params");
  p.set("sensors", "rgbd", 3);
  EXPECT_TRUE(RgbdOdometryPlugin::optionsFrom(p).ok());
  core::ParameterMap bad = p;
  bad.set("max_correspondence_distance", -1.0, 4);
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(bad).error(),
              HasSubstr("max_correspondence_distance"));
  core::ParameterMap typo = p;
  typo.set("strid", 2, 5);
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(typo).error(), HasSubstr("strid"));
  core::ParameterMap stride = p;
  stride.set("stride", 0, 6);
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(stride).error(), HasSubstr("stride"));
  core::ParameterMap depth = p;
  depth.set("max_depth", 0.2, 7);
  EXPECT_THAT(RgbdOdometryPlugin::optionsFrom(depth).error(), HasSubstr("max_depth"));
}

}  // namespace
}  // namespace omnimapper::plugins
