// Sensor-to-base transforms, static and time-varying.
#include "omnimapper/core/mapper/sensor_frames.h"

#include <gtest/gtest.h>

namespace omnimapper::core {
namespace {

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

Pose3 rotZ(double a, const Eigen::Vector3d& t) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())), t);
}

TEST(SensorFramesTest, StaticTransformMapsPointsAndMotion) {
  SensorFrames frames;
  const Pose3 T_b_s(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized())),
      Eigen::Vector3d(0.5, -0.2, 1.0));
  frames.setStatic("lidar", T_b_s);
  EXPECT_FALSE(frames.isDynamic("lidar"));
  auto T = frames.T_base_sensor3("lidar", sec(42));
  ASSERT_TRUE(T.ok());
  EXPECT_TRUE(T->isApprox(T_b_s, 1e-15));

  const Eigen::Vector3d p_s(1, 2, 3);
  auto p_b = frames.pointToBase("lidar", sec(0), p_s);
  ASSERT_TRUE(p_b.ok());
  EXPECT_TRUE(p_b->isApprox(T_b_s * p_s, 1e-12));

  // Base motion seen by the sensor, mapped back to the base.
  const Pose3 T_b0_b1 = rotZ(0.2, Eigen::Vector3d(1.0, 0.1, 0.0));
  const Pose3 T_s0_s1 = T_b_s.inverse() * T_b0_b1 * T_b_s;
  auto back = frames.relativeToBase("lidar", sec(0), sec(1), T_s0_s1);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->isApprox(T_b0_b1, 1e-12));
}

TEST(SensorFramesTest, DynamicTransformIsEvaluatedAtEachTime) {
  SensorFrames frames;
  // A spinning mount: 0.5 rad/s about the base z axis, 0.3 m forward.
  auto mount = [](Timestamp t) { return rotZ(0.5 * t.toSeconds(), Eigen::Vector3d(0.3, 0, 0.2)); };
  ASSERT_TRUE(frames.setDynamic("spinner", SensorFrames::Functor3(mount)).ok());
  EXPECT_TRUE(frames.isDynamic("spinner"));
  EXPECT_TRUE(frames.T_base_sensor3("spinner", sec(2))->isApprox(mount(sec(2)), 1e-15));

  const Pose3 T_b0_b1 = rotZ(-0.1, Eigen::Vector3d(0.8, -0.2, 0.05));
  const Timestamp t0 = sec(1.0), t1 = sec(1.7);
  // What the sensor measures: its own motion, with the mount turning in between.
  const Pose3 T_s0_s1 = mount(t0).inverse() * T_b0_b1 * mount(t1);
  auto back = frames.relativeToBase("spinner", t0, t1, T_s0_s1);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->isApprox(T_b0_b1, 1e-12));
  // A static-transform assumption would be wrong here: the check has teeth.
  const Pose3 wrong = mount(t0) * T_s0_s1 * mount(t0).inverse();
  EXPECT_FALSE(wrong.isApprox(T_b0_b1, 1e-3));

  EXPECT_FALSE(frames.setDynamic("null", SensorFrames::Functor3()).ok());
}

TEST(SensorFramesTest, PlanarQueriesAndLifting) {
  SensorFrames frames;
  frames.setStatic("laser", Pose2(0.2, 0.1, 0.5));
  frames.setStatic("flat3d", rotZ(0.4, Eigen::Vector3d(1, 2, 0)));
  frames.setStatic("tilted",
                   Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX())),
                         Eigen::Vector3d(0, 0, 0)));
  ASSERT_TRUE(frames
                  .setDynamic("wheel", SensorFrames::Functor2(
                                           [](Timestamp t) { return Pose2(0, 0, t.toSeconds()); }))
                  .ok());

  EXPECT_TRUE(frames.T_base_sensor2("laser", sec(0))->isApprox(Pose2(0.2, 0.1, 0.5)));
  const Pose3 lifted = *frames.T_base_sensor3("laser", sec(0));
  EXPECT_NEAR(lifted.translation().z(), 0.0, 0.0);
  EXPECT_TRUE(toPlanar(lifted, 1e-12)->isApprox(Pose2(0.2, 0.1, 0.5), 1e-12));
  EXPECT_TRUE(frames.T_base_sensor2("flat3d", sec(0))->isApprox(Pose2(1, 2, 0.4), 1e-12));
  auto tilted = frames.T_base_sensor2("tilted", sec(0));
  ASSERT_FALSE(tilted.ok());
  EXPECT_NE(tilted.error().find("tilted"), std::string::npos);
  EXPECT_NEAR(frames.T_base_sensor2("wheel", sec(0.25))->theta(), 0.25, 1e-12);

  const Pose2 T_b0_b1(0.5, 0.1, 0.2);
  const Pose2 T_b_s(0.2, 0.1, 0.5);
  auto back = frames.relativeToBase("laser", sec(0), sec(1), T_b_s.inverse() * T_b0_b1 * T_b_s);
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->isApprox(T_b0_b1, 1e-12));
  auto p = frames.pointToBase("laser", sec(0), Eigen::Vector2d(1, 0));
  EXPECT_TRUE(p->isApprox(T_b_s * Eigen::Vector2d(1, 0), 1e-12));
}

TEST(SensorFramesTest, UnknownSensorListsKnownOnes) {
  SensorFrames frames;
  frames.setStatic("imu", Pose3());
  frames.setStatic("gps", Pose3());
  auto r = frames.T_base_sensor3("camera", sec(0));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("camera"), std::string::npos);
  EXPECT_NE(r.error().find("gps imu"), std::string::npos);
  EXPECT_EQ(frames.sensors(), (std::vector<std::string>{"gps", "imu"}));
}

}  // namespace
}  // namespace omnimapper::core
