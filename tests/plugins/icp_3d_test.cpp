// icp_3d: loop closure on the synthetic street, driven out and back on the
// other side of the road, with drifted pose estimates (the FakeMapperContext
// hands the plugin whatever the test sets), so the loop factors must come
// from the clouds, not from the guesses.
#include "omnimapper/plugins/icp_3d.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <random>

#include "lidar_scene.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/between_factor.h"
#include "plugin_test_context.h"

namespace omnimapper::plugins {
namespace {

using core::Pose3;
using core::Timestamp;

Pose3 toPose(const Eigen::Isometry3d& T) {
  return Pose3(Eigen::Matrix3d(T.linear()), T.translation());
}

/// Out along y = -2.5 m, a U-turn, back along y = +2.5 m, another U-turn and
/// out again in the first lane: 1 s and 1.5 m per scan. The return leg sees
/// the street from the other lane and direction, the last leg repeats the first.
std::vector<Eigen::Isometry3d> outAndBack() {
  std::vector<Eigen::Isometry3d> poses;
  const auto at = [](double x, double y, double yaw) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(x, y, 1.7);
    return T;
  };
  for (double x = 0.0; x <= 36.0; x += 1.5) poses.push_back(at(x, -2.5, 0.0));
  for (int k = 1; k < 8; ++k) {
    const double a = -M_PI / 2 + M_PI * k / 8.0;
    poses.push_back(at(36.0 + 2.5 * std::cos(a), 2.5 * std::sin(a), a + M_PI / 2));
  }
  for (double x = 36.0; x >= 0.0; x -= 1.5) poses.push_back(at(x, 2.5, M_PI));
  for (int k = 1; k < 8; ++k) {
    const double a = M_PI / 2 + M_PI * k / 8.0;
    poses.push_back(at(2.5 * std::cos(a), 2.5 * std::sin(a), a + M_PI / 2));
  }
  for (double x = 0.0; x <= 15.0; x += 1.5) poses.push_back(at(x, -2.5, 0.0));
  return poses;
}

struct LoopRun {
  std::vector<test::FakeMapperContext::AddedFactor> factors;
  Icp3dStats stats;
  std::vector<Eigen::Isometry3d> truth;
  std::map<Timestamp, core::Key> poses;
};

/// Scan k of sensor "lidar" at `t` (element id k + 1).
core::Element lidarElement(std::size_t k, Timestamp t, std::shared_ptr<core::PointCloud> cloud) {
  cloud->width = static_cast<std::uint32_t>(cloud->points.size());
  core::Element e;
  e.id = k + 1;
  e.stamp = t;
  e.sensor = "lidar";
  e.raw = std::move(cloud);
  return e;
}

/// Drift: the estimates wander by `drift_per_step` m sideways and
/// `yaw_per_step` rad per scan, plus a constant `offset` after the U-turn.
LoopRun runLoop(const Icp3dOptions& options, double drift_per_step, double yaw_per_step,
                const Eigen::Vector3d& offset) {
  if (std::getenv("ICP3D_DEBUG")) spdlog::set_level(spdlog::level::debug);
  test::FakeMapperContext mapper(3);
  auto plugin = Icp3dPlugin::create("loops", options);
  EXPECT_TRUE(plugin.ok()) << plugin.error();
  EXPECT_TRUE((*plugin)->start(mapper).ok());
  test::LidarScene scene(21);
  LoopRun run;
  run.truth = outAndBack();
  for (std::size_t k = 0; k < run.truth.size(); ++k) {
    const Timestamp t = Timestamp::fromSeconds(10.0 + k);
    Eigen::Isometry3d drifted = run.truth[k];
    drifted.prerotate(Eigen::AngleAxisd(yaw_per_step * k, Eigen::Vector3d::UnitZ()));
    drifted.translation() += Eigen::Vector3d(0.0, drift_per_step * k, 0.0);
    if (k > 25) drifted.translation() += offset;
    mapper.setEstimate(mapper.getSymbolAtTime(t), core::Variable::fromPose3(toPose(drifted)));
    auto cloud = std::make_shared<core::PointCloud>();
    for (const auto& p : scene.scanFrom(run.truth[k], 10000, 50.0, 0.02))
      cloud->points.push_back(p.cast<float>());
    EXPECT_TRUE((*plugin)->process(lidarElement(k, t, cloud)).ok());
  }
  run.factors = mapper.factors();
  const Icp3dStats& st = (*plugin)->stats();
  std::printf(
      "icp_3d: %zu keyframes, %zu candidates, %zu loops (%zu by scan context), %zu rejected\n",
      st.keyframes, st.candidates, st.loops, st.scan_context_loops, st.rejected);
  (*plugin)->stop();  // logs the stage times
  run.stats = (*plugin)->stats();
  run.poses = mapper.poses();
  return run;
}

Icp3dOptions options() {
  Icp3dOptions o;
  o.sensors = {"lidar"};
  o.keyframe_distance = 1.4;
  o.min_time_gap = 15.0;
  return o;
}

/// Loops from a first-leg keyframe (scan index <= 24, before the U-turn).
std::size_t loopsFromTheFirstLeg(const LoopRun& run) {
  std::map<core::Key, std::size_t> index;
  std::size_t k = 0;
  for (const auto& [t, key] : run.poses) index[key] = k++;
  std::size_t n = 0;
  for (const auto& f : run.factors) n += index.at(f.factor->keys()[0]) <= 24 ? 1 : 0;
  return n;
}

/// Every loop factor's measurement against the true relative pose.
void expectLoopsMatchTheTruth(const LoopRun& run, double max_translation, double max_angle) {
  std::map<core::Key, std::size_t> index;
  std::size_t k = 0;
  for (const auto& [t, key] : run.poses) index[key] = k++;
  for (const auto& f : run.factors) {
    EXPECT_TRUE(f.metadata.loop_closure);
    const auto* b = dynamic_cast<const core::BetweenPose3Factor*>(f.factor.get());
    ASSERT_NE(b, nullptr);
    const std::size_t i = index.at(f.factor->keys()[0]), j = index.at(f.factor->keys()[1]);
    const Eigen::Isometry3d gt = run.truth[i].inverse() * run.truth[j];
    const Pose3 err = toPose(gt).between(b->measurement());
    EXPECT_LT(err.translation().norm(), max_translation) << i << " -> " << j;
    EXPECT_LT(2.0 * std::acos(std::min(1.0, std::abs(err.rotation().w()))), max_angle)
        << i << " -> " << j;
  }
}

TEST(Icp3d, ClosesTheLoopFromDriftedEstimates) {
  const LoopRun run = runLoop(options(), 0.04, 0.004, Eigen::Vector3d::Zero());
  EXPECT_GE(run.stats.loops, 20u);
  EXPECT_EQ(run.factors.size(), run.stats.loops);
  expectLoopsMatchTheTruth(run, 0.10, 1.0 * M_PI / 180.0);
  // The stage clocks ran.
  EXPECT_GT(run.stats.prepare_s, 0.0);
  EXPECT_GT(run.stats.search_s, 0.0);
  EXPECT_GT(run.stats.verify_s, 0.0);
}

TEST(Icp3d, DegenerateAndUnusableCloudsNeverBecomeLoops) {
  // The out-and-back drive over a bare floor (x, y and yaw unobservable),
  // with an all-NaN, an empty and a 5-point cloud among the keyframes: no
  // error, no crash, and no loop factor however close the estimates are.
  test::FakeMapperContext mapper(3);
  auto plugin = Icp3dPlugin::create("loops", options());
  ASSERT_TRUE(plugin.ok());
  ASSERT_TRUE((*plugin)->start(mapper).ok());
  const auto truth = outAndBack();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-30.0f, 30.0f);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::size_t k = 0; k < truth.size(); ++k) {
    const Timestamp t = Timestamp::fromSeconds(10.0 + k);
    mapper.setEstimate(mapper.getSymbolAtTime(t), core::Variable::fromPose3(toPose(truth[k])));
    auto cloud = std::make_shared<core::PointCloud>();
    if (k == 3) {
      cloud->points.assign(2000, Eigen::Vector3f(nan, nan, nan));
    } else if (k == 5) {
      cloud->points.assign(5, Eigen::Vector3f(1.0f, 2.0f, -1.7f));
    } else if (k != 7) {  // 7: empty
      for (int i = 0; i < 1500; ++i) cloud->points.emplace_back(u(rng), u(rng), -1.7f);
    }
    ASSERT_TRUE((*plugin)->process(lidarElement(k, t, cloud)).ok()) << "scan " << k;
  }
  EXPECT_GT((*plugin)->stats().candidates, 0u);
  EXPECT_EQ((*plugin)->stats().loops, 0u);
  EXPECT_TRUE(mapper.factors().empty());
}

TEST(Icp3d, ScanContextFindsLoopsTheEstimatesMissed) {
  // 40 m off after the U-turn: no keyframe is within loop_radius of its true place.
  const LoopRun run = runLoop(options(), 0.0, 0.0, Eigen::Vector3d(40.0, 25.0, 0.0));
  EXPECT_GE(run.stats.scan_context_loops, 3u);
  EXPECT_GE(loopsFromTheFirstLeg(run), 3u);
  expectLoopsMatchTheTruth(run, 0.10, 1.0 * M_PI / 180.0);
  // Without Scan Context the first leg (40 m away in the estimates) is never revisited.
  Icp3dOptions off = options();
  off.scan_context = false;
  const LoopRun blind = runLoop(off, 0.0, 0.0, Eigen::Vector3d(40.0, 25.0, 0.0));
  EXPECT_EQ(loopsFromTheFirstLeg(blind), 0u);
  expectLoopsMatchTheTruth(blind, 0.10, 1.0 * M_PI / 180.0);
}

TEST(Icp3d, RejectsBadInputAndNeedsA3dMap) {
  test::FakeMapperContext flat(2);
  auto plugin = Icp3dPlugin::create("loops", options());
  ASSERT_TRUE(plugin.ok());
  EXPECT_FALSE((*plugin)->start(flat).ok());
  test::FakeMapperContext mapper(3);
  ASSERT_TRUE((*plugin)->start(mapper).ok());
  core::Element wrong;
  wrong.sensor = "lidar";
  wrong.raw = std::make_shared<core::LaserScan>();
  EXPECT_FALSE((*plugin)->process(wrong).ok());
  core::ParameterMap p("plugins.loops");
  p.set("sensors", "lidar");
  p.set("min_fitness", 1.5, 9);
  auto o = Icp3dPlugin::optionsFrom(p);
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error(), ::testing::HasSubstr("plugins.loops.min_fitness (line 9)"));
}

TEST(ScanContext, SamePlaceTurnedGivesTheYaw) {
  test::LidarScene scene(4);
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity();
  a.translation() = Eigen::Vector3d(20.0, 0.0, 1.7);
  Eigen::Isometry3d b = a;
  b.rotate(Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()));
  const ScanContext ca(scene.scanFrom(a, 20000, 50.0, 0.02), ScanContextOptions());
  const ScanContext cb(scene.scanFrom(b, 20000, 50.0, 0.02), ScanContextOptions());
  const ScanContext::Match m = ca.match(cb);
  EXPECT_LT(m.distance, 0.15);
  // T_a_b = Rz(0.6): within one sector (6 deg).
  EXPECT_NEAR(std::remainder(m.yaw - 0.6, 2 * M_PI), 0.0, 0.11);
  Eigen::Isometry3d far = Eigen::Isometry3d::Identity();
  far.translation() = Eigen::Vector3d(140.0, 0.0, 1.7);
  const ScanContext cf(scene.scanFrom(far, 20000, 50.0, 0.02), ScanContextOptions());
  EXPECT_GT(ca.match(cf).distance, m.distance);
}

}  // namespace
}  // namespace omnimapper::plugins
