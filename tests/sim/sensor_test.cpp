// Ground truth and sensor models: the loops close and stay clear of walls,
// the kinematics (what the IMU reads) agree with the poses, odometry without
// noise integrates to the ground truth, and with noise its drift statistics
// match the configured parameters; laser, lidar and depth returns lie on the
// world's surfaces when seen from the ground-truth pose.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "omnimapper/sim/ground_truth.h"
#include "omnimapper/sim/scenario.h"
#include "omnimapper/sim/sensor_models.h"
#include "surface_distance.h"

namespace omnimapper::sim {
namespace {

struct Loop {
  Scenario scenario;
  GroundTruth gt;
};

Loop makeLoop(const std::string& world, double duration = 0.0) {
  auto sc = makeScenario(world);
  EXPECT_TRUE(sc.ok());
  TrajectoryOptions o;
  o.duration_s = duration;
  auto gt = GroundTruth::generate(*sc, o);
  EXPECT_TRUE(gt.ok()) << gt.error();
  return {std::move(sc).value(), std::move(gt).value()};
}

std::vector<double> grid(double rate, double end) {
  std::vector<double> t;
  for (int k = 0; k / rate <= end; ++k) {
    t.push_back(k / rate);
  }
  return t;
}

TEST(SimGroundTruth, LoopsCloseAndKeepClearOfObstacles) {
  for (const std::string& name : scenarioNames()) {
    const Loop l = makeLoop(name);
    const GroundTruth& gt = l.gt;
    EXPECT_GT(gt.duration(), 30.0) << name;
    EXPECT_LT(gt.duration(), 300.0) << name;
    // Back at the start, so a loop closure is possible.
    EXPECT_LT((gt.planePose(gt.duration()).translation() - l.scenario.waypoints.front()).norm(),
              0.3)
        << name;
    // 0.25 m of clearance at wheel height all the way round (no wall crossed).
    for (double t = 0.0; t <= gt.duration(); t += 0.05) {
      const core::Pose3 T = gt.pose(t);
      const Eigen::Vector3d o = T * Eigen::Vector3d(0, 0, 0.2);
      for (int i = 0; i < 16; ++i) {
        const double a = 2 * M_PI * i / 16;
        const Eigen::Vector3d d = T.rotation() * Eigen::Vector3d(std::cos(a), std::sin(a), 0.0);
        ASSERT_FALSE(l.scenario.world.raycast(o, d, 0.25)) << name << " t=" << t;
      }
    }
    // Speed within the limits.
    for (double t = 0.0; t <= gt.duration(); t += 0.1) {
      ASSERT_LE(gt.kinematics(t).speed, l.scenario.limits.max_speed + 1e-9);
      ASSERT_GE(gt.kinematics(t).speed, 0.0);
    }
  }
}

TEST(SimGroundTruth, KinematicsMatchTheMotion) {
  const Loop l = makeLoop("campus");  // sloped: gravity has components along x and y
  const GroundTruth& gt = l.gt;
  const double h = 1e-3;
  const Eigen::Vector3d g(0, 0, -GroundTruth::kGravity);
  for (int k = 100; k < 9000; k += 97) {
    const double t = (k + 0.5) * 0.01;  // mid-interval, so t +- h stays within one control step
    const core::Pose3 a = gt.pose(t - h), b = gt.pose(t), c = gt.pose(t + h);
    const Eigen::Vector3d acc =
        (a.translation() - 2.0 * b.translation() + c.translation()) / (h * h);
    const Kinematics kin = gt.kinematics(t);
    EXPECT_NEAR((b.rotationMatrix() * kin.specific_force + g - acc).norm(), 0.0, 1e-4) << t;
    const Eigen::Vector3d w =
        core::logQuaternion(a.rotation().conjugate() * c.rotation()) / (2 * h);
    EXPECT_NEAR((w - kin.angular_velocity).norm(), 0.0, 1e-6) << t;
    const Eigen::Vector3d v = (c.translation() - a.translation()) / (2 * h);
    EXPECT_NEAR(v.norm(), kin.speed, 1e-5) << t;
  }
}

TEST(SimOdometry, WithoutNoiseIntegratesToGroundTruth) {
  const Loop l = makeLoop("office");
  OdometryOptions o;
  o.scale_error = o.yaw_rate_bias = o.speed_sigma = o.yaw_rate_sigma = 0.0;
  Rng rng(1, "odometry");
  const auto od = simulateOdometry(l.gt, o, grid(50.0, l.gt.duration()), &rng);
  ASSERT_GT(od.size(), 1000u);
  for (const OdometrySample& s : od) {
    ASSERT_TRUE(s.pose.isApprox(l.gt.planePose(s.t), 1e-9)) << s.t;
  }
}

TEST(SimOdometry, ScaleErrorAndHeadingDriftAreExact) {
  const Loop l = makeLoop("office");
  const std::vector<double> t = grid(50.0, l.gt.duration());
  OdometryOptions o;
  o.speed_sigma = o.yaw_rate_sigma = 0.0;
  o.scale_error = 0.02;
  o.yaw_rate_bias = 0.003;
  Rng rng(1, "odometry");
  const auto od = simulateOdometry(l.gt, o, t, &rng);
  double measured = 0.0;
  for (const auto& s : od) {
    measured += s.step_distance;
  }
  const double truth = l.gt.distance(t.back());
  EXPECT_NEAR(measured / truth, 1.02, 1e-6);
  // Heading: true heading change plus bias * time, unwrapped.
  double true_turn = 0.0, meas_turn = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    true_turn += core::wrapAngle(l.gt.planePose(t[k]).theta() - l.gt.planePose(t[k - 1]).theta());
    meas_turn += od[k].step_yaw;
  }
  EXPECT_NEAR(meas_turn - true_turn, 0.003 * t.back(), 1e-9);
}

TEST(SimOdometry, WhiteNoiseDriftMatchesSigma) {
  // Per step of dt the heading error gains dt * n_w, n_w ~ N(0, s^2), so after
  // time T its variance is s^2 dt T; likewise the distance error with speed_sigma.
  const Loop l = makeLoop("corridor", 40.0);
  const double rate = 50.0, dt = 1.0 / rate;
  const std::vector<double> t = grid(rate, 40.0);
  OdometryOptions o;
  o.scale_error = o.yaw_rate_bias = 0.0;
  o.speed_sigma = 0.05;
  o.yaw_rate_sigma = 0.02;
  double true_turn = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    true_turn += core::wrapAngle(l.gt.planePose(t[k]).theta() - l.gt.planePose(t[k - 1]).theta());
  }
  const double true_dist = l.gt.distance(t.back());
  const int runs = 300;
  double var_h = 0.0, var_d = 0.0;
  for (int seed = 0; seed < runs; ++seed) {
    Rng rng(static_cast<std::uint64_t>(seed), "odometry");
    const auto od = simulateOdometry(l.gt, o, t, &rng);
    double turn = 0.0, dist = 0.0;
    for (std::size_t k = 1; k < od.size(); ++k) {
      turn += od[k].step_yaw;
      dist += od[k].step_distance;
    }
    var_h += (turn - true_turn) * (turn - true_turn) / runs;
    var_d += (dist - true_dist) * (dist - true_dist) / runs;
  }
  const double T = t.back() - t.front();
  EXPECT_NEAR(var_h / (0.02 * 0.02 * dt * T), 1.0, 0.25);
  EXPECT_NEAR(var_d / (0.05 * 0.05 * dt * T), 1.0, 0.25);
}

TEST(SimLaser2d, ReturnsLieOnSurfacesAndNoiseMatches) {
  const Loop l = makeLoop("office");
  Laser2dOptions o;
  o.range_sigma = 0.0;
  o.outlier_fraction = 0.0;
  Rng rng(1, "laser");
  int on_surface = 0, max_range = 0;
  for (double t = 0.0; t < l.gt.duration(); t += 5.0) {
    const core::Pose3 T = l.gt.pose(t) * core::Pose3(Eigen::Quaterniond::Identity(),
                                                     Eigen::Vector3d(0, 0, o.mount_z));
    const auto r = simulateLaser2d(l.scenario.world, T, o, &rng);
    ASSERT_EQ(r.size(), 361u);
    for (int i = 0; i < kLaserBeams; ++i) {
      if (r[i] == o.max_range) {
        ++max_range;
        continue;
      }
      const double a = kLaserFirstAngle + kLaserAngleStep * i;
      const Eigen::Vector3d p = T * Eigen::Vector3d(r[i] * std::cos(a), r[i] * std::sin(a), 0.0);
      ASSERT_LT(testing::surfaceDistance(l.scenario.world, p), 1e-9);
      ++on_surface;
    }
  }
  EXPECT_GT(on_surface, 5000);
  // Noise: residuals against the exact scan have the configured sigma (no
  // outliers); without range noise, the share of changed beams is the outlier fraction.
  const core::Pose3 T =
      l.gt.pose(10.0) * core::Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0, 0, 0.3));
  const auto exact = simulateLaser2d(l.scenario.world, T, o, &rng);
  Laser2dOptions noisy = o, spiky = o;
  noisy.range_sigma = 0.05;
  spiky.outlier_fraction = 0.1;
  double sum2 = 0.0;
  int n = 0, outliers = 0, total = 0;
  for (int scan = 0; scan < 40; ++scan) {
    const auto r = simulateLaser2d(l.scenario.world, T, noisy, &rng);
    const auto q = simulateLaser2d(l.scenario.world, T, spiky, &rng);
    for (int i = 0; i < kLaserBeams; ++i) {
      if (exact[i] >= o.max_range - 1.0) {
        continue;
      }
      sum2 += (r[i] - exact[i]) * (r[i] - exact[i]);
      ++n;
      ++total;
      if (q[i] != exact[i]) {
        ++outliers;
      }
    }
  }
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05, 0.004);
  EXPECT_NEAR(static_cast<double>(outliers) / total, 0.1, 0.02);
}

TEST(SimLidar3d, PointsFromTheGroundTruthPoseLieOnSurfaces) {
  for (const char* name : {"office", "campus"}) {
    const Loop l = makeLoop(name);
    Lidar3dOptions o;
    o.range_sigma = 0.0;
    o.azimuth_step_deg = 1.0;
    Rng rng(1, "lidar");
    const core::Pose3 T =
        l.gt.pose(20.0) * core::Pose3(Eigen::Quaterniond::Identity(),
                                      Eigen::Vector3d(o.mount_x, o.mount_y, o.mount_z));
    const auto pts = simulateLidar3d(l.scenario.world, T, o, &rng);
    EXPECT_GT(pts.size(), 2000u) << name;
    for (const LidarPoint& p : pts) {
      const Eigen::Vector3d q(p.x, p.y, p.z);
      ASSERT_LT(testing::surfaceDistance(l.scenario.world, T * q), 1e-4 + 1e-6 * q.norm()) << name;
      ASSERT_GE(p.intensity, 0.0f);
      ASSERT_LE(p.intensity, 255.0f);
    }
  }
}

TEST(SimRgbd, DepthBackProjectsOntoSurfaces) {
  const Loop l = makeLoop("office");
  RgbdOptions o;
  const CameraIntrinsics K = CameraIntrinsics::freiburg1(160, 120);
  EXPECT_NEAR(K.fx, 517.3 / 4, 1e-12);
  const core::Pose3 T_wc = l.gt.pose(30.0) * cameraMount(o);
  const auto depth = renderDepth(l.scenario.world, T_wc, K, 20.0);
  int valid = 0;
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      const double z = depth[v * K.width + u];
      if (z <= 0.0) {
        continue;
      }
      ++valid;
      const Eigen::Vector3d pc((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
      ASSERT_LT(testing::surfaceDistance(l.scenario.world, T_wc * pc), 1e-5);
    }
  }
  EXPECT_EQ(valid, K.width * K.height);  // indoors every pixel sees a surface
  // The optical axis looks forward and 10 deg down.
  const Eigen::Vector3d axis = cameraMount(o).rotation() * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(axis.x(), std::cos(10 * M_PI / 180), 1e-12);
  EXPECT_NEAR(axis.z(), -std::sin(10 * M_PI / 180), 1e-12);
}

TEST(SimRng, SeedsAndStreamsAreIndependent) {
  Rng a(1, "x"), b(1, "x"), c(2, "x"), d(1, "y");
  const std::uint64_t va = a.next();
  EXPECT_EQ(va, b.next());
  EXPECT_NE(va, c.next());
  EXPECT_NE(va, d.next());
  Rng r(5, "n");
  double s = 0.0, s2 = 0.0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal(2.0);
    s += x;
    s2 += x * x;
  }
  EXPECT_NEAR(s / n, 0.0, 0.03);
  EXPECT_NEAR(std::sqrt(s2 / n), 2.0, 0.03);
}

}  // namespace
}  // namespace omnimapper::sim
