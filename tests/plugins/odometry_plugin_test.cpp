// OdometryPlugin: interpolation is exact on a constant-twist log (pose and
// velocity input, 2D and 3D), the covariance is a random walk (splitting an
// interval splits the variance), the answers' kinds, the extrinsic, and
// file mode with its errors.
#include "omnimapper/plugins/odometry_plugin.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>

#include "ceres_mapper.h"
#include "numeric_element.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/io/numeric_record.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using core::Pose2;
using core::Pose3;
using core::RelativeMotion;
using core::Timestamp;
using ::testing::HasSubstr;

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

// A constant body twist: T(t) = Exp(xi * t).
const Pose3::Tangent& twist3() {
  static const Pose3::Tangent xi =
      (Pose3::Tangent() << 0.8, 0.1, 0.05, 0.02, -0.03, 0.3).finished();
  return xi;
}
Pose3 truth3(double t) { return Pose3::Exp(twist3() * t); }
Pose2 truth2(double t) { return Pose2::Exp(Eigen::Vector3d(1.2, 0.0, 0.4) * t); }

core::Element record(core::ElementId id, double t, const std::vector<std::string>& names,
                     const std::vector<double>& values) {
  return omnimapper::testing::numericElement(id, t, "odometry", names, values);
}

OdometryOptions elementMode() {
  OdometryOptions o;
  o.sensors = {"odometry"};
  return o;
}

std::unique_ptr<OdometryPlugin> make(const OdometryOptions& o) {
  auto p = OdometryPlugin::create("odom", o);
  EXPECT_TRUE(p.ok()) << p.error();
  return p.ok() ? std::move(p).value() : nullptr;
}

TEST(OdometryPluginTest, InterpolationIsExactOnAConstantTwistPoseLog3D) {
  auto odom = make(elementMode());
  for (int k = 0; k <= 20; ++k) {  // 5 Hz, sparse on purpose
    const double t = 0.2 * k;
    const Pose3 p = truth3(t);
    const auto& q = p.rotation();
    ASSERT_TRUE(odom->process(record(k, t, {"x", "y", "z", "qx", "qy", "qz", "qw"},
                                     {p.translation().x(), p.translation().y(), p.translation().z(),
                                      q.x(), q.y(), q.z(), q.w()}))
                    .ok());
  }
  // Between samples, across several samples, and on sample stamps.
  for (auto [t0, t1] : {std::pair{0.05, 0.13}, {0.37, 2.91}, {0.4, 0.6}, {1.234, 3.999}}) {
    const RelativeMotion m = odom->relativePose(sec(t0), sec(t1));
    ASSERT_TRUE(m.isAvailable());
    const Pose3 expected = truth3(t0).between(truth3(t1));
    EXPECT_TRUE(m.T_b0_b1.pose3().isApprox(expected, 1e-9))
        << t0 << " " << t1 << ": " << m.T_b0_b1.pose3().toString() << " vs " << expected.toString();
  }
}

TEST(OdometryPluginTest, InterpolationIsExactOnAConstantTwistPoseLog2D) {
  auto odom = make(elementMode());
  for (int k = 0; k <= 10; ++k) {
    const double t = 0.5 * k;
    const Pose2 p = truth2(t);
    ASSERT_TRUE(odom->process(record(k, t, {"x", "y", "theta"}, {p.x(), p.y(), p.theta()})).ok());
  }
  const RelativeMotion m = odom->relativePose(sec(0.3), sec(4.1));
  ASSERT_TRUE(m.isAvailable());
  ASSERT_EQ(m.T_b0_b1.type().kind, core::VariableKind::kPose2);  // planar log, no mapper: 2D
  EXPECT_TRUE(m.T_b0_b1.pose2().isApprox(truth2(0.3).between(truth2(4.1)), 1e-9));
  EXPECT_EQ(m.covariance.rows(), 3);
}

TEST(OdometryPluginTest, IntegratedVelocityMatchesTheConstantTwistMotion) {
  auto odom = make(elementMode());
  // v, omega held constant: the integrated log is the exact constant-twist motion.
  for (int k = 0; k <= 40; ++k) {
    ASSERT_TRUE(odom->process(record(k, 0.1 * k, {"v", "omega"}, {1.2, 0.4})).ok());
  }
  const RelativeMotion m = odom->relativePose(sec(0.25), sec(3.55));
  ASSERT_TRUE(m.isAvailable());
  EXPECT_TRUE(m.T_b0_b1.pose2().isApprox(truth2(0.25).between(truth2(3.55)), 1e-9));
  // The last sample's twist has no duration yet: data reaches 4.0 s only.
  EXPECT_EQ(odom->relativePose(sec(1.0), sec(4.05)).kind, RelativeMotion::Kind::kNotYetAvailable);

  auto odom3 = make(elementMode());
  for (int k = 0; k <= 10; ++k) {
    ASSERT_TRUE(odom3->addTwist(sec(0.3 * k), twist3().head<3>(), twist3().tail<3>()).ok());
  }
  const RelativeMotion m3 = odom3->relativePose(sec(0.1), sec(2.95));
  ASSERT_TRUE(m3.isAvailable());
  EXPECT_TRUE(m3.T_b0_b1.pose3().isApprox(truth3(0.1).between(truth3(2.95)), 1e-9));
}

TEST(OdometryPluginTest, CovarianceIsARandomWalkThatSplitsExactly) {
  OdometryOptions o = elementMode();
  o.noise.translation_sigma_per_metre = 0.1;
  o.noise.translation_sigma_per_second = 0.01;
  o.noise.rotation_sigma_per_radian = 0.2;
  o.noise.rotation_sigma_per_metre = 0.03;
  o.noise.rotation_sigma_per_second = 0.02;
  auto odom = make(o);
  for (int k = 0; k <= 10; ++k) {
    const Pose2 p = truth2(0.5 * k);
    ASSERT_TRUE(
        odom->process(record(k, 0.5 * k, {"x", "y", "theta"}, {p.x(), p.y(), p.theta()})).ok());
  }
  const auto whole = odom->relativePose(sec(1.0), sec(4.0));
  const auto a = odom->relativePose(sec(1.0), sec(2.3));
  const auto b = odom->relativePose(sec(2.3), sec(4.0));
  ASSERT_TRUE(whole.isAvailable() && a.isAvailable() && b.isAvailable());
  EXPECT_NEAR(whole.covariance(0, 0), a.covariance(0, 0) + b.covariance(0, 0), 1e-12);
  EXPECT_NEAR(whole.covariance(2, 2), a.covariance(2, 2) + b.covariance(2, 2), 1e-12);
  // The numbers: 3 s at 1.2 m/s turning 0.4 rad/s; the path length is the sum
  // of the chords between samples (6 of them, 0.5 s each, radius 3 m).
  const double d = 6.0 * 2.0 * 3.0 * std::sin(0.1), rot = 1.2, dt = 3.0;
  EXPECT_NEAR(whole.covariance(0, 0), 0.01 * d + 1e-4 * dt, 1e-9);
  EXPECT_NEAR(whole.covariance(2, 2), 0.04 * rot + 0.0009 * d + 0.0004 * dt, 1e-9);
  EXPECT_DOUBLE_EQ(whole.covariance(0, 1), 0.0);
}

TEST(OdometryPluginTest, AnswerKinds) {
  auto odom = make(elementMode());
  EXPECT_EQ(odom->relativePose(sec(0), sec(1)).kind, RelativeMotion::Kind::kNotYetAvailable);
  for (int k = 1; k <= 5; ++k) ASSERT_TRUE(odom->addPose(sec(k), truth3(k)).ok());
  EXPECT_EQ(odom->relativePose(sec(0.5), sec(2)).kind,
            RelativeMotion::Kind::kNever);  // before data
  EXPECT_EQ(odom->relativePose(sec(2), sec(6)).kind, RelativeMotion::Kind::kNotYetAvailable);
  EXPECT_TRUE(odom->relativePose(sec(1), sec(5)).isAvailable());
  EXPECT_FALSE(odom->addPose(sec(5), truth3(5)).ok());  // not after the last sample
  EXPECT_FALSE(odom->addPose(sec(4), truth3(4)).ok());

  OdometryOptions gappy = elementMode();
  gappy.max_gap_s = 1.5;
  auto g = make(gappy);
  for (double t : {0.0, 1.0, 2.0, 5.0, 6.0}) ASSERT_TRUE(g->addPose(sec(t), truth3(t)).ok());
  EXPECT_TRUE(g->relativePose(sec(0.5), sec(2.0)).isAvailable());
  EXPECT_EQ(g->relativePose(sec(1.5), sec(5.5)).kind,
            RelativeMotion::Kind::kNever);  // spans 2 -> 5
  EXPECT_TRUE(g->relativePose(sec(5.0), sec(6.0)).isAvailable());

  EXPECT_FALSE(odom->process(record(9, 9.0, {"a", "b"}, {1, 2})).ok());
  core::Element no_raw;
  no_raw.stamp = sec(10);
  EXPECT_THAT(odom->process(no_raw).message(), HasSubstr("no numeric record"));
}

// Issue 15: a bounded-history Mapper tells its sources what has retired; the
// plugin then holds O(window) samples, with the same answers after t.
TEST(OdometryPluginTest, ForgetBeforeDropsOnlyWhatTheRetiredPastNeeded) {
  auto odom = make(elementMode());
  auto keep = make(elementMode());
  for (int k = 0; k < 6000; ++k) {
    ASSERT_TRUE(odom->addPose(sec(0.01 * k), truth3(0.01 * k)).ok());
    ASSERT_TRUE(keep->addPose(sec(0.01 * k), truth3(0.01 * k)).ok());
  }
  odom->forgetBefore(sec(10.0));  // 1000 samples before: below the bulk threshold, kept
  EXPECT_EQ(odom->numSamples(), 6000u);
  odom->forgetBefore(sec(40.005));  // 4000 before, more than half: dropped
  EXPECT_EQ(odom->numSamples(), 2000u);
  // An interval starting at the boundary still interpolates from the sample before it.
  for (const auto& [t0, t1] : {std::pair{40.005, 41.0}, std::pair{45.0, 59.99}}) {
    const RelativeMotion a = odom->relativePose(sec(t0), sec(t1));
    const RelativeMotion b = keep->relativePose(sec(t0), sec(t1));
    ASSERT_TRUE(a.isAvailable() && b.isAvailable()) << t0;
    EXPECT_LT((a.T_b0_b1.value() - b.T_b0_b1.value()).norm(), 1e-12) << t0;
    EXPECT_LT((a.covariance - b.covariance).norm(), 1e-12) << t0;
  }
  EXPECT_EQ(odom->relativePose(sec(30.0), sec(41.0)).kind, RelativeMotion::Kind::kNever);
}

TEST(OdometryPluginTest, ExtrinsicMapsSensorMotionToTheBase) {
  auto mapper = testing::makeCeresMapper(2);
  ASSERT_TRUE(mapper);
  const Pose2 T_base_sensor(0.5, -0.2, 0.3);
  mapper->sensorFrames().setStatic("odometry", T_base_sensor);
  auto odom = make(elementMode());
  ASSERT_TRUE(odom->start(*mapper).ok());
  for (int k = 0; k <= 4; ++k) {
    const Pose2 p = truth2(k);
    ASSERT_TRUE(odom->process(record(k, k, {"x", "y", "theta"}, {p.x(), p.y(), p.theta()})).ok());
  }
  const auto m = odom->relativePose(sec(1), sec(3));
  ASSERT_TRUE(m.isAvailable());
  const Pose2 expected = T_base_sensor * truth2(1).between(truth2(3)) * T_base_sensor.inverse();
  EXPECT_TRUE(m.T_b0_b1.pose2().isApprox(expected, 1e-9));
  // The covariance went through the adjoint: translation and rotation now correlate.
  EXPECT_GT(std::abs(m.covariance(0, 2)) + std::abs(m.covariance(1, 2)), 1e-9);
}

TEST(OdometryPluginTest, FileModeReadsTheWholeLogAndCreatesKeyframes) {
  const auto dir = testing::scratchDir("odometry_file");
  {
    std::ofstream out(dir / "wheel.csv");
    out << "t,x,y,theta\n" << std::setprecision(17);
    for (int k = 0; k <= 50; ++k) {
      const Pose2 p = truth2(0.1 * k);
      out << 0.1 * k << ',' << p.x() << ',' << p.y() << ',' << p.theta() << '\n';
    }
  }
  core::ParameterMap params("plugins.odom.params");
  params.set("file", (dir / "wheel.csv").string(), 4);
  params.set("pose_period", 1.0, 5);
  auto options = OdometryPlugin::optionsFrom(params);
  ASSERT_TRUE(options.ok()) << options.error();
  auto odom = make(*options);
  EXPECT_EQ(odom->numSamples(), 51u);
  EXPECT_EQ(odom->relativePose(sec(4), sec(6)).kind, RelativeMotion::Kind::kNever);  // all known
  auto mapper = testing::makeCeresMapper(2);
  ASSERT_TRUE(mapper);
  ASSERT_TRUE(odom->start(*mapper).ok());
  EXPECT_EQ(mapper->statistics().poses, 6u);  // 0, 1, ..., 5 s
  EXPECT_TRUE(mapper->findSymbolAtTime(sec(3)).has_value());

  std::ofstream(dir / "bad.csv") << "t,x,y,theta\n0,0,0,0\n1,1,0\n";
  core::ParameterMap bad("plugins.odom.params");
  bad.set("file", (dir / "bad.csv").string());
  auto made = OdometryPlugin::create("odom", *OdometryPlugin::optionsFrom(bad));
  ASSERT_FALSE(made.ok());
  EXPECT_THAT(made.error(), HasSubstr("bad.csv:3: expected 4 comma-separated fields"));
}

TEST(OdometryPluginTest, ParametersAreChecked) {
  core::ParameterMap p("plugins.odom.params");
  EXPECT_THAT(OdometryPlugin::optionsFrom(p).error(), HasSubstr("give either `sensors`"));
  p.set("sensors", "odometry");
  p.set("translation_sigma_per_meter", 0.1, 7);
  EXPECT_THAT(
      OdometryPlugin::optionsFrom(p).error(),
      HasSubstr("plugins.odom.params.translation_sigma_per_meter (line 7): unknown parameter; "
                "did you mean 'translation_sigma_per_metre'?"));
  core::ParameterMap q("plugins.odom.params");
  q.set("sensors", "odometry");
  q.set("rotation_sigma_per_radian", -1.0, 9);
  EXPECT_THAT(OdometryPlugin::optionsFrom(q).error(),
              HasSubstr("rotation_sigma_per_radian (line 9): -1 is out of range [0, 1e+06]"));
  q.set("rotation_sigma_per_radian", "big", 9);
  EXPECT_THAT(OdometryPlugin::optionsFrom(q).error(), HasSubstr("expected a double, got string"));
}

}  // namespace
}  // namespace omnimapper::plugins
