// runner::runMapping in-process: a full odometry + GPS run, pacing by an
// injected fake clock (no sleeps), stopping early with everything written,
// lazy loading under a memory budget, element-error policies, and the setup
// errors (unknown plugin type, unknown sensor, bad parameter).
#include "omnimapper/runner/run_mapping.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "odometry_gps_dataset.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_overrides.h"
#include "test_data.h"

namespace omnimapper::runner {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;

struct Fixture {
  explicit Fixture(const std::string& name, double duration_s = 30.0) {
    dir = omnimapper::testing::scratchDir(name);
    omnimapper::testing::OdometryGpsSpec spec;
    spec.duration_s = duration_s;
    data = omnimapper::testing::writeOdometryGpsDataset(dir / "data", spec);
    EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  }
  io::Config config(bool gps, const std::string& extra = "") const {
    auto c = io::parseConfig(
        omnimapper::testing::odometryGpsConfig(dir / "data", dir / "out", gps, data.start, extra),
        "test.yaml");
    EXPECT_TRUE(c.ok()) << c.error();
    return *c;
  }
  std::filesystem::path dir;
  omnimapper::testing::OdometryGpsDataset data;
  core::PluginRegistry registry;
};

// A wall clock that only moves when someone sleeps on it.
class FakeTime : public core::TimeSource {
 public:
  std::int64_t nowNs() const override { return now_.load(); }
  void sleepUntilNs(std::int64_t wall_ns) override {
    if (wall_ns > now_.load()) now_.store(wall_ns);
  }

 private:
  std::atomic<std::int64_t> now_{0};
};

TEST(RunMappingTest, OdometryPlusGpsRunWritesTheTrajectoryAndSummary) {
  Fixture f("run_inprocess");
  io::Config config = f.config(true, "clock: {as_fast_as_possible: true}\n");
  std::vector<RunProgress> progress;
  RunControl control;
  control.progress_period_s = 0.0;
  control.on_progress = [&](const RunProgress& p) { progress.push_back(p); };
  auto s = runMapping(config, f.registry, control);
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_TRUE(s->status.ok()) << s->status.message();
  EXPECT_FALSE(s->interrupted);
  EXPECT_EQ(s->elements_read, f.data.truth.size() + f.data.gps_fixes);
  EXPECT_EQ(s->poses, f.data.gps_fixes);
  EXPECT_EQ(s->trajectory.size(), s->poses);  // the final trajectory, for compare
  EXPECT_EQ(s->factors_by_plugin.at("gps"), f.data.gps_fixes);
  EXPECT_EQ(s->factors_by_plugin.at("odom"), f.data.gps_fixes - 1);
  EXPECT_EQ(s->factors_by_plugin.count("null_motion"), 0u);
  EXPECT_EQ(s->loop_closures, 0u);
  EXPECT_GT(s->optimisation_time_s, 0.0);
  ASSERT_TRUE(s->peak_memory_kb.has_value());
  EXPECT_GT(*s->peak_memory_kb, 0u);
  EXPECT_EQ(s->mapper.source_timeouts, 0u);
  ASSERT_FALSE(progress.empty());
  EXPECT_TRUE(progress.back().done);
  EXPECT_DOUBLE_EQ(*progress.back().fraction, 1.0);
  EXPECT_NEAR(*progress[progress.size() / 2].fraction, 0.5, 0.1);

  const std::string text = formatSummary(*s);
  EXPECT_THAT(text, HasSubstr("poses:             31"));
  EXPECT_THAT(text, HasSubstr("gps 31"));
  EXPECT_THAT(text, HasSubstr("peak memory:"));
  // No landmarks in this map: no landmarks row, an empty map in the summary.
  EXPECT_TRUE(s->landmarks.empty());
  EXPECT_THAT(text, Not(HasSubstr("landmarks:")));
  RunSummary with = *s;
  with.landmarks = {{"Plane3", 7}, {"Point3", 2}};
  EXPECT_THAT(formatSummary(with), HasSubstr("landmarks:         9 (Plane3 7, Point3 2)"));

  auto traj = io::readTrajectory(f.dir / "out" / "trajectory.tum");
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_EQ(traj->size(), f.data.gps_fixes);
  for (const char* file :
       {"trajectory.kitti", "trajectory.times.txt", "graph.g2o", "graph.dot", "graph.json"}) {
    EXPECT_TRUE(std::filesystem::exists(f.dir / "out" / file)) << file;
  }
}

TEST(RunMappingTest, PlaybackIsPacedByTheClock) {
  Fixture f("run_paced", 20.0);
  io::Config config = f.config(true, "clock: {rate: 4.0}\n");
  auto fake = std::make_shared<FakeTime>();
  RunControl control;
  control.time_source = fake;
  auto s = runMapping(config, f.registry, control);
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_TRUE(s->status.ok()) << s->status.message();
  // 20 s of data at 4x: the loop waited 5 s of (fake) wall time, not more.
  EXPECT_NEAR(static_cast<double>(fake->nowNs()) * 1e-9, 5.0, 0.06);
}

TEST(RunMappingTest, StopFlagFinishesCleanlyWithOutputsWritten) {
  Fixture f("run_stop", 60.0);
  io::Config config = f.config(true, "clock: {as_fast_as_possible: true}\n");
  std::atomic<bool> stop{false};
  RunControl control;
  control.stop = &stop;
  control.progress_period_s = 0.0;
  control.on_progress = [&](const RunProgress& p) {
    if (p.elements >= 200) stop.store(true);
  };
  auto s = runMapping(config, f.registry, control);
  ASSERT_TRUE(s.ok()) << s.error();
  EXPECT_TRUE(s->status.ok()) << s->status.message();
  EXPECT_TRUE(s->interrupted);
  EXPECT_EQ(s->elements_read, 200u);
  auto traj = io::readTrajectory(f.dir / "out" / "trajectory.tum");
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_GT(traj->size(), 10u);
  EXPECT_LT(traj->size(), f.data.gps_fixes);
  EXPECT_EQ(traj->size(), s->poses);
  EXPECT_THAT(formatSummary(*s), HasSubstr("interrupted"));
}

TEST(RunMappingTest, LazyLoadingStaysWithinTheMemoryBudget) {
  Fixture f("run_lazy");
  io::Config config = f.config(true, "clock: {as_fast_as_possible: true}\n");
  config.dataset.lazy = true;
  config.dataset.memory_budget_mb = 0.01;  // ~10 kB: a few dozen records at once
  auto s = runMapping(config, f.registry);
  ASSERT_TRUE(s.ok()) << s.error();
  ASSERT_TRUE(s->status.ok()) << s->status.message();
  EXPECT_EQ(s->poses, f.data.gps_fixes);
  EXPECT_EQ(s->trajectory.size(), s->poses);  // the final trajectory, for compare
  EXPECT_GT(s->raw_peak_bytes, 0u);
  EXPECT_LE(s->raw_peak_bytes, static_cast<std::size_t>(0.01 * 1024 * 1024));
  EXPECT_EQ(s->budget_refusals, 0u);
}

TEST(RunMappingTest, ElementErrorsFailOrSkipAsConfigured) {
  Fixture f("run_element_errors", 10.0);
  // A GPS log without y: the plugin rejects every fix.
  std::ofstream(f.dir / "data" / "gps.csv") << "t,x\n0,1\n1,2\n2,3\n";
  io::Config config = f.config(true, "clock: {as_fast_as_possible: true}\n");
  auto failed = runMapping(config, f.registry);
  ASSERT_TRUE(failed.ok()) << failed.error();
  ASSERT_FALSE(failed->status.ok());
  EXPECT_THAT(failed->status.message(), HasSubstr("gps.csv:2: gps 'gps': needs columns x,y"));
  EXPECT_TRUE(std::filesystem::exists(f.dir / "out" / "trajectory.tum"));  // still written

  config.run.element_errors = io::ElementErrorPolicy::kSkip;
  auto skipped = runMapping(config, f.registry);
  ASSERT_TRUE(skipped.ok());
  EXPECT_TRUE(skipped->status.ok()) << skipped->status.message();
  EXPECT_EQ(skipped->element_errors, 3u);
}

TEST(RunMappingTest, SetupErrorsNameTheConfigAndWhatIsWrong) {
  Fixture f("run_setup_errors", 5.0);
  io::Config config = f.config(true);
  config.plugins[1].type = "gsp";
  auto unknown = runMapping(config, f.registry);
  ASSERT_FALSE(unknown.ok());
  EXPECT_THAT(unknown.error(), HasSubstr("plugin 'gps': unknown type 'gsp'; did you mean 'gps'?"));
  EXPECT_THAT(unknown.error(), HasSubstr("(pose plugins: graph_odometry, imu_preintegration, "
                                         "lidar_odometry, odometry; measurement plugins: gps, "
                                         "graph_edges, icp_3d, lidar_odometry_between, "
                                         "plane_landmarks, plane_relations, "
                                         "rgbd_odometry, scan_matcher_2d)"));

  config = f.config(true);
  config.plugins[1].sensors = {"gnss"};
  auto sensor = runMapping(config, f.registry);
  ASSERT_FALSE(sensor.ok());
  EXPECT_THAT(sensor.error(),
              HasSubstr("subscribes to sensor 'gnss', which the dataset does not have"));
  EXPECT_THAT(sensor.error(), HasSubstr("(it has: gps, odometry)"));

  config = f.config(true);
  config.plugins[0].params.set("max_gapp", 1.0, 17);
  auto param = runMapping(config, f.registry);
  ASSERT_FALSE(param.ok());
  EXPECT_THAT(param.error(),
              HasSubstr("pose plugin 'odom' (type odometry): plugins.odom.params.max_gapp "
                        "(line 17): unknown parameter; did you mean 'max_gap'?"));

  config = f.config(true);
  config.dataset.path = f.dir / "missing";
  auto reader = runMapping(config, f.registry);
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.error(), HasSubstr("missing' does not exist"));

  config = f.config(true);
  config.output.plugins[0].type = "trajectories";
  auto output = runMapping(config, f.registry);
  ASSERT_FALSE(output.ok());
  EXPECT_THAT(output.error(), HasSubstr("unknown output plugin type 'trajectories'"));
}

// `run --dataset A --dataset B`: the paths go to the config's datasets in
// order; more paths than datasets is an error naming the fix.
TEST(RunOverridesTest, RepeatedDatasetPathsFillTheDatasetsList) {
  auto c = io::parseConfig(
      "datasets:\n  - {type: euroc, path: a}\n  - {type: csv_log, path: b}\n", "two.yaml",
      "/base");
  ASSERT_TRUE(c.ok()) << c.error();
  RunOverrides o;
  o.dataset = "/data/euroc";
  o.extra_datasets = {"/data/gnss"};
  ASSERT_TRUE(applyOverrides(o, "command-line", &*c).ok());
  EXPECT_EQ(c->dataset.path, "/data/euroc");
  EXPECT_EQ(c->extra_datasets.at(0).path, "/data/gnss");
  o.extra_datasets = {"/data/gnss", "/data/more"};
  const core::Status s = applyOverrides(o, "command-line", &*c);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("3 dataset paths given, but the config lists 2"));
}

}  // namespace
}  // namespace omnimapper::runner
