// io::formatConfig: the YAML a run saves as OUT/config.yaml reads back into
// the same settings -- every section, defaults included, plugin parameters
// keeping their types -- and formatting that again gives the same text.
#include <gtest/gtest.h>

#include <variant>

#include "omnimapper/io/config.h"

namespace omnimapper::io {
namespace {

const char* const kConfig = R"(dataset:
  type: carmen
  path: /data/log "quoted".gz
  mode: window
  start: 10.5
  end: 20
  error_policy: reorder
  lazy: true
  memory_budget_mb: 64
  params: {sensors: "flaser,flaser_odom", rate: 2.0, count: 3, flag: false, list: [1, 2.5]}
sensors:
  - {id: flaser, frame: laser, extrinsic: [0.1, 0.0, 0.05]}
plugins:
  - {type: odometry, name: odom, kind: pose, sensors: [flaser_odom], params: {noise: {a: 1e-3}}}
  - {type: scan_matcher_2d, name: laser, sensors: [flaser, flaser_odom]}
backend: {mode: sliding, solver: dogleg, linear_solver: dense_qr, window_size: 7, lag: 9}
mapper: {dimension: 2, commit_delay: 0.25, time_tolerance: 0.001, initial_pose: [1, 2, 0.5],
         anchor: {mode: constant}}
clock: {as_fast_as_possible: true, max_sleep: 0.01}
output:
  dir: out/run
  report: false
  plugins:
    - {type: trajectory, name: traj, params: {formats: [tum, kitti]}}
run: {commit_period: 0.5, element_errors: skip}
logging: {level: warn}
)";

TEST(ConfigFormat, RoundTripsEverySetting) {
  auto parsed = parseConfig(kConfig, "in.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const std::string text = formatConfig(*parsed);
  auto again = parseConfig(text, "out.yaml");
  ASSERT_TRUE(again.ok()) << again.error() << "\n" << text;
  EXPECT_EQ(formatConfig(*again), text);

  const Config& c = *again;
  EXPECT_EQ(c.dataset.type, "carmen");
  EXPECT_EQ(c.dataset.path.string(), "/data/log \"quoted\".gz");
  EXPECT_EQ(c.dataset.mode, core::ReadMode::kTimeWindow);
  EXPECT_DOUBLE_EQ(*c.dataset.start_s, 10.5);
  EXPECT_DOUBLE_EQ(*c.dataset.end_s, 20.0);
  EXPECT_EQ(c.dataset.error_policy, OrderPolicy::kReorder);
  EXPECT_TRUE(c.dataset.lazy);
  EXPECT_DOUBLE_EQ(c.dataset.memory_budget_mb, 64.0);
  // Parameter types survive: a real stays a real even when integral.
  EXPECT_TRUE(std::holds_alternative<double>(*c.dataset.params.find("rate")));
  EXPECT_TRUE(std::holds_alternative<std::int64_t>(*c.dataset.params.find("count")));
  EXPECT_TRUE(std::holds_alternative<bool>(*c.dataset.params.find("flag")));
  EXPECT_EQ(std::get<std::string>(*c.dataset.params.find("sensors")), "flaser,flaser_odom");
  EXPECT_EQ(std::get<std::vector<double>>(*c.dataset.params.find("list")),
            (std::vector<double>{1.0, 2.5}));
  ASSERT_EQ(c.sensors.size(), 1u);
  EXPECT_EQ(c.sensors[0].frame, "laser");
  EXPECT_DOUBLE_EQ(std::get<core::Pose2>(c.sensors[0].extrinsic).x(), 0.1);
  ASSERT_EQ(c.plugins.size(), 2u);
  EXPECT_EQ(c.plugins[0].kind, PluginConfig::Kind::kPose);
  EXPECT_DOUBLE_EQ(std::get<double>(*c.plugins[0].params.find("noise.a")), 1e-3);
  EXPECT_EQ(c.plugins[1].sensors, (std::vector<std::string>{"flaser", "flaser_odom"}));
  EXPECT_EQ(c.backend.mode, core::BackendMode::kSliding);
  EXPECT_EQ(c.backend.solver, core::SolverType::kDogleg);
  EXPECT_EQ(c.backend.linear_solver, core::LinearSolver::kDenseQR);
  EXPECT_EQ(c.backend.window_size, 7);
  EXPECT_EQ(c.backend.lag, 9);
  EXPECT_EQ(c.mapper.dimension, 2);
  EXPECT_EQ(c.mapper.time_tolerance_ns, 1000000);
  EXPECT_DOUBLE_EQ(c.mapper.initial_pose2.theta(), 0.5);
  EXPECT_EQ(c.mapper.anchor, core::AnchorMode::kConstant);
  EXPECT_TRUE(c.clock.as_fast_as_possible);
  EXPECT_DOUBLE_EQ(c.clock.max_sleep_s, 0.01);
  EXPECT_EQ(c.output.dir.string(), "out/run");
  EXPECT_FALSE(c.output.report);
  ASSERT_EQ(c.output.plugins.size(), 1u);
  EXPECT_EQ(std::get<std::string>(*c.output.plugins[0].params.find("formats")), "tum,kitti");
  EXPECT_DOUBLE_EQ(c.run.commit_period_s, 0.5);
  EXPECT_EQ(c.run.element_errors, ElementErrorPolicy::kSkip);
  EXPECT_EQ(c.logging.level, "warn");
}

TEST(ConfigFormat, DefaultsAndThreeDimensionalPoses) {
  auto parsed = parseConfig(
      "dataset: {type: kitti_velodyne}\n"
      "sensors: [{id: velodyne, extrinsic: [0, 0, 1.7, 0, 0, 0.6, 0.8]}]\n",
      "in.yaml");
  ASSERT_TRUE(parsed.ok()) << parsed.error();
  const std::string text = formatConfig(*parsed);
  EXPECT_NE(text.find("  report: true\n"), std::string::npos) << "report defaults to true";
  EXPECT_NE(text.find("  mode: stream\n"), std::string::npos);
  auto again = parseConfig(text, "out.yaml");
  ASSERT_TRUE(again.ok()) << again.error() << "\n" << text;
  EXPECT_EQ(formatConfig(*again), text);
  const auto& T = std::get<core::Pose3>(again->sensors[0].extrinsic);
  EXPECT_DOUBLE_EQ(T.translation().z(), 1.7);
  EXPECT_NEAR(T.rotation().z(), 0.6, 1e-15);
  EXPECT_EQ(again->mapper.dimension, 3);
  EXPECT_TRUE(again->output.plugins.empty());
}

TEST(ConfigFormat, ReportIsABoolean) {
  auto bad = parseConfig("dataset: {type: x}\noutput: {report: maybe}\n", "in.yaml");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("output.report"), std::string::npos) << bad.error();
}

}  // namespace
}  // namespace omnimapper::io
