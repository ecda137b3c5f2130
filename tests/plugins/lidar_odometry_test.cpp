// lidar_odometry: the KISS-ICP pipeline on a synthetic street (fresh random
// points every scan, 2 cm range noise), and the plugin in both roles against
// a FakeMapperContext (no Mapper, no Ceres).
#include "omnimapper/plugins/lidar_odometry.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "lidar_scene.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/between_factor.h"
#include "plugin_test_context.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;

double angleBetween(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle();
}

LidarOdometryPipelineOptions streetOptions() {
  LidarOdometryPipelineOptions o;
  o.max_range = 50.0;  // voxel 0.5 m
  return o;
}

Timestamp stampOf(int k) { return Timestamp::fromSeconds(100.0 + 0.1 * k); }

TEST(LidarOdometryPipeline, TracksASyntheticStreetWithLowDrift) {
  test::LidarScene scene(3);
  const auto truth = test::LidarScene::drive(40);
  LidarOdometryPipeline pipeline(streetOptions());
  Eigen::Isometry3d last_est = Eigen::Isometry3d::Identity();
  double worst_step = 0.0;
  for (int k = 0; k < static_cast<int>(truth.size()); ++k) {
    const auto scan = scene.scanFrom(truth[k], 20000, 50.0, 0.02);
    auto step = pipeline.registerScan(scan, stampOf(k));
    ASSERT_TRUE(step.ok()) << step.error();
    EXPECT_EQ(step->first, k == 0);
    if (k > 0) {
      // Relative motion of this step against the truth's.
      const Eigen::Isometry3d est_rel = last_est.inverse() * step->T_odom_lidar;
      const Eigen::Isometry3d gt_rel = truth[k - 1].inverse() * truth[k];
      worst_step = std::max(worst_step, (est_rel.translation() - gt_rel.translation()).norm());
    }
    last_est = step->T_odom_lidar;
  }
  // The odometry frame is the first scan's: compare T_0^-1 T_k.
  const Eigen::Isometry3d gt_end = truth.front().inverse() * truth.back();
  const double path = 39.0;
  const double end_error = (last_est.translation() - gt_end.translation()).norm();
  EXPECT_LT(end_error / path, 0.005) << "end error " << end_error << " m over " << path << " m";
  EXPECT_LT(angleBetween(last_est, gt_end), 0.2 * M_PI / 180.0);
  EXPECT_LT(worst_step, 0.05);
  EXPECT_GT(pipeline.localMap().size(), 1000u);
}

TEST(LidarOdometryPipeline, AdaptiveThresholdShrinksFromItsInitialValue) {
  test::LidarScene scene(5);
  const auto truth = test::LidarScene::drive(15);
  LidarOdometryPipeline pipeline(streetOptions());
  double first = 0.0, last = 0.0;
  for (int k = 0; k < 15; ++k) {
    auto step = pipeline.registerScan(scene.scanFrom(truth[k], 15000, 50.0, 0.02), stampOf(k));
    ASSERT_TRUE(step.ok()) << step.error();
    if (k == 1) first = step->threshold;
    last = step->threshold;
  }
  EXPECT_DOUBLE_EQ(first, 2.0);  // no motion sample yet
  EXPECT_LT(last, 1.0);          // deviations from constant velocity are small
}

TEST(LidarOdometryPipeline, RefusesTinyEmptyAndNanScansWithoutCrashing) {
  LidarOdometryPipeline pipeline(streetOptions());
  auto empty = pipeline.registerScan({}, stampOf(0));
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.error(), ::testing::HasSubstr("only 0 points"));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> nans(5000, Eigen::Vector3d(nan, 1.0, 2.0));
  EXPECT_FALSE(pipeline.registerScan(nans, stampOf(1)).ok());
  std::vector<Eigen::Vector3d> far(5000, Eigen::Vector3d(500.0, 0.0, 0.0));  // beyond max_range
  EXPECT_FALSE(pipeline.registerScan(far, stampOf(2)).ok());
  // Still usable afterwards.
  test::LidarScene scene(1);
  EXPECT_TRUE(
      pipeline
          .registerScan(scene.scanFrom(Eigen::Isometry3d::Identity(), 5000, 50.0, 0.0), stampOf(3))
          .ok());
  // Stamps must increase.
  EXPECT_FALSE(
      pipeline
          .registerScan(scene.scanFrom(Eigen::Isometry3d::Identity(), 5000, 50.0, 0.0), stampOf(3))
          .ok());
}

TEST(LidarOdometryPipeline, FlatFloorDoesNotCrashOrExplode) {
  // Only a ground plane: x, y and yaw are unobservable; the pose must stay
  // finite and near the prediction (identity motion).
  LidarOdometryPipeline pipeline(streetOptions());
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int k = 0; k < 5; ++k) {
    std::vector<Eigen::Vector3d> floor;
    for (int i = 0; i < 8000; ++i) floor.emplace_back(u(rng), u(rng), -1.7);
    auto step = pipeline.registerScan(floor, stampOf(k));
    ASSERT_TRUE(step.ok()) << step.error();
    EXPECT_TRUE(step->T_odom_lidar.matrix().allFinite());
    EXPECT_LT(step->T_odom_lidar.translation().norm(), 1.0);
  }
}

TEST(LidarOdometryPipeline, CorridorDoesNotCrashOrSlideAlongItsAxis) {
  // A floor and two walls along x, the same from every point of the axis:
  // motion along x is unobservable; the estimate must stay finite and near
  // the (standing) prediction.
  LidarOdometryPipeline pipeline(streetOptions());
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> along(-40.0, 40.0), across(-2.0, 2.0), up(-1.7, 1.3);
  for (int k = 0; k < 5; ++k) {
    std::vector<Eigen::Vector3d> corridor;
    for (int i = 0; i < 9000; ++i) {
      switch (i % 3) {
        case 0:
          corridor.emplace_back(along(rng), across(rng), -1.7);
          break;
        case 1:
          corridor.emplace_back(along(rng), -2.0, up(rng));
          break;
        default:
          corridor.emplace_back(along(rng), 2.0, up(rng));
          break;
      }
    }
    auto step = pipeline.registerScan(corridor, stampOf(k));
    ASSERT_TRUE(step.ok()) << step.error();
    EXPECT_TRUE(step->T_odom_lidar.matrix().allFinite());
    EXPECT_LT(step->T_odom_lidar.translation().norm(), 1.0);
    EXPECT_LT(Eigen::AngleAxisd(step->T_odom_lidar.linear()).angle(), 0.05);
  }
}

TEST(LidarOdometryPipeline, VerticalAngleCorrectionTiltsAboutTheHorizontalAxis) {
  const Eigen::Vector3d p(10.0, 0.0, 0.0);
  const Eigen::Vector3d q = correctVerticalAngle(p, 0.01);
  EXPECT_NEAR(q.norm(), p.norm(), 1e-12);  // a rotation keeps the range
  EXPECT_NEAR(std::atan2(q.z(), q.x()), 0.01, 1e-12);
  EXPECT_NEAR(q.y(), 0.0, 1e-12);
  EXPECT_EQ(correctVerticalAngle(Eigen::Vector3d(0, 0, 5), 0.01), Eigen::Vector3d(0, 0, 5));
}

TEST(LidarOdometryOptions, SchemaNamesTheKeyAndItsRange) {
  core::ParameterMap p("plugins.lidar");
  p.set("sensors", "velodyne");
  p.set("max_range", -3.0, 7);
  auto o = LidarOdometryPlugin::optionsFrom(p);
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error(), ::testing::HasSubstr("plugins.lidar.max_range (line 7)"));
  core::ParameterMap q("plugins.lidar");
  q.set("sensors", "velodyne");
  q.set("max_rnage", 3.0);
  auto bad = LidarOdometryPlugin::optionsFrom(q);
  ASSERT_FALSE(bad.ok());
  EXPECT_THAT(bad.error(), ::testing::HasSubstr("max_range"));  // did you mean
}

// ---- the plugin ------------------------------------------------------------------

core::Element cloudElement(int k, const std::vector<Eigen::Vector3d>& points) {
  auto cloud = std::make_shared<core::PointCloud>();
  for (const auto& p : points) cloud->points.push_back(p.cast<float>());
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  core::Element e;
  e.id = static_cast<core::ElementId>(k + 1);
  e.stamp = stampOf(k);
  e.sensor = "velodyne";
  e.raw = cloud;
  return e;
}

LidarOdometryOptions pluginOptions() {
  LidarOdometryOptions o;
  o.sensors = {"velodyne"};
  o.pipeline = streetOptions();
  return o;
}

template <typename Plugin>
struct DrivenPlugin {
  std::unique_ptr<Plugin> plugin;        ///< null when it failed to be made or to start
  std::vector<Eigen::Isometry3d> truth;  ///< T_world_sensor of each scan
};

// The plugin `made` returned, started on `mapper` and fed scans 0..n-1
// (`points` each, 2 cm noise) of LidarScene(seed) along LidarScene::drive(n);
// any failure on the way (making, starting, a refused scan) fails the test.
template <typename Plugin>
DrivenPlugin<Plugin> startAndDrive(core::Result<std::unique_ptr<Plugin>> made,
                                   test::FakeMapperContext& mapper, unsigned seed, int n,
                                   std::size_t points) {
  DrivenPlugin<Plugin> out;
  EXPECT_TRUE(made.ok()) << made.error();
  if (!made.ok()) return out;
  const core::Status started = (*made)->start(mapper);
  EXPECT_TRUE(started.ok()) << started.message();
  if (!started.ok()) return out;
  out.plugin = std::move(made).value();
  test::LidarScene scene(seed);
  out.truth = test::LidarScene::drive(n);
  for (int k = 0; k < n; ++k) {
    const core::Status s =
        out.plugin->process(cloudElement(k, scene.scanFrom(out.truth[k], points, 50.0, 0.02)));
    EXPECT_TRUE(s.ok()) << "scan " << k << ": " << s.message();
    if (!s.ok()) break;
  }
  return out;
}

TEST(LidarOdometryPlugin, CreatesPosesAndAnswersRelativeMotionBetweenScans) {
  test::FakeMapperContext mapper(3);
  const auto run =
      startAndDrive(LidarOdometryPlugin::create("lidar", pluginOptions()), mapper, 11, 12, 15000);
  ASSERT_FALSE(HasFailure());
  const auto& plugin = run.plugin;
  const auto& truth = run.truth;
  EXPECT_EQ(mapper.poses().size(), 12u);
  EXPECT_EQ(mapper.attached().size(), 12u);
  // Every stage was timed, and the stages lie within the pipeline's total.
  const LidarOdometryStats st = plugin->stats();
  EXPECT_GT(st.stages.preprocess, 0.0);
  EXPECT_GT(st.stages.downsample, 0.0);
  EXPECT_GT(st.stages.registration, 0.0);
  EXPECT_GT(st.stages.map_update, 0.0);
  EXPECT_GT(st.attach_s, 0.0);
  EXPECT_LE(
      st.stages.preprocess + st.stages.downsample + st.stages.registration + st.stages.map_update,
      st.registration_s);
  // Between two scans and at an interpolated stamp.
  const auto m = plugin->relativePose(stampOf(2), stampOf(9));
  ASSERT_TRUE(m.isAvailable());
  const Eigen::Isometry3d gt = truth[2].inverse() * truth[9];
  EXPECT_LT((m.T_b0_b1.pose3().translation() - gt.translation()).norm(), 0.05);
  const Timestamp mid = Timestamp::fromSeconds(100.45);
  EXPECT_TRUE(plugin->relativePose(stampOf(0), mid).isAvailable());
  // Beyond the last scan: not yet, then never once the stream is complete.
  EXPECT_EQ(plugin->relativePose(stampOf(5), stampOf(20)).kind,
            core::RelativeMotion::Kind::kNotYetAvailable);
  plugin->stop();
  EXPECT_EQ(plugin->relativePose(stampOf(5), stampOf(20)).kind, core::RelativeMotion::Kind::kNever);
  // The covariance grows with the distance travelled.
  const auto near = plugin->relativePose(stampOf(2), stampOf(3));
  EXPECT_LT(near.covariance(0, 0), m.covariance(0, 0));
}

TEST(LidarOdometryPlugin, KeyframesByDistanceAndAWrongPayloadIsAnError) {
  test::FakeMapperContext mapper(3);
  LidarOdometryOptions o = pluginOptions();
  o.keyframe_distance = 2.5;
  const auto run = startAndDrive(LidarOdometryPlugin::create("lidar", o), mapper, 13, 10, 12000);
  ASSERT_FALSE(HasFailure());
  const auto& plugin = run.plugin;
  EXPECT_EQ(mapper.poses().size(), 4u);  // 0, 3, 6, 9 m
  core::Element wrong;
  wrong.sensor = "velodyne";
  wrong.raw = std::make_shared<core::LaserScan>();
  EXPECT_FALSE(plugin->process(wrong).ok());
  // A scan with no points is counted as a failure, not an error.
  EXPECT_TRUE(plugin->process(cloudElement(20, {})).ok());
  EXPECT_EQ(plugin->stats().failures, 1u);
}

TEST(LidarOdometryPlugin, NeedsA3dMap) {
  test::FakeMapperContext mapper(2);
  auto plugin = LidarOdometryPlugin::create("lidar", pluginOptions());
  ASSERT_TRUE(plugin.ok());
  EXPECT_FALSE((*plugin)->start(mapper).ok());
}

TEST(LidarOdometryBetweenPlugin, AddsOneBetweenFactorPerKeyframePair) {
  test::FakeMapperContext mapper(3);
  const auto run = startAndDrive(LidarOdometryBetweenPlugin::create("lidar", pluginOptions()),
                                 mapper, 17, 8, 12000);
  ASSERT_FALSE(HasFailure());
  const auto& truth = run.truth;
  const auto factors = mapper.factors();
  ASSERT_EQ(factors.size(), 7u);
  const auto* f = dynamic_cast<const core::BetweenPose3Factor*>(factors[3].factor.get());
  ASSERT_NE(f, nullptr);
  const Eigen::Isometry3d gt = truth[3].inverse() * truth[4];
  EXPECT_LT((f->measurement().translation() - gt.translation()).norm(), 0.03);
  EXPECT_EQ(factors[3].metadata.plugin, "lidar");
}

}  // namespace
}  // namespace omnimapper::plugins
