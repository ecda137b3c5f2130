// `omnimapper plugins [--describe TYPE]` (the real binary): the registered
// types by kind, one type's parameter table (the same rows the registry
// keeps), and an unknown type as an error with a suggestion.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>

#include "cli_test_util.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/builtin_plugins.h"

namespace omnimapper {
namespace {

using ::testing::HasSubstr;
using testing::runOmnimapper;
using testing::slurp;

std::filesystem::path logFile(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("omnimapper_plugins_" + name + "_" + std::to_string(::getpid()) + ".log");
}

TEST(PluginsCommandTest, ListsTheTypesByKind) {
  const auto log = logFile("list");
  ASSERT_EQ(runOmnimapper({"plugins"}, log), 0) << slurp(log);
  const std::string out = slurp(log);
  EXPECT_THAT(out, HasSubstr("measurement plugins: gps graph_edges icp_3d lidar_odometry_between plane_landmarks "
                             "plane_relations rgbd_odometry scan_matcher_2d\n"));
  EXPECT_THAT(out, HasSubstr("pose plugins: graph_odometry imu_preintegration lidar_odometry odometry\n"));
  EXPECT_THAT(out, HasSubstr("output plugins: graph landmarks occupancy_grid pointcloud_map trajectory tsdf_mesh\n"));
  EXPECT_THAT(out, HasSubstr("dataset readers: carmen csv_log euroc g2o_graph kaist kitti_velodyne pcd_sequence "
                             "redwood seven_scenes tum_rgbd\n"));
  std::filesystem::remove(log);
}

TEST(PluginsCommandTest, DescribePrintsTheRegisteredTable) {
  core::PluginRegistry registry;
  ASSERT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  const core::ParamTable* table =
      registry.parameters(core::PluginKind::kMeasurement, "scan_matcher_2d");
  ASSERT_NE(table, nullptr);
  const auto log = logFile("describe");
  ASSERT_EQ(runOmnimapper({"plugins", "--describe", "scan_matcher_2d"}, log), 0) << slurp(log);
  EXPECT_EQ(slurp(log), "scan_matcher_2d (measurement plugin)\n\n" + table->markdown());
  EXPECT_THAT(table->markdown(),
              HasSubstr("| `keyframe_angle_deg` | number | `10` | deg | `[0, 360]` |"));

  ASSERT_EQ(runOmnimapper({"plugins", "--describe", "kaist"}, log), 0) << slurp(log);
  EXPECT_THAT(slurp(log), HasSubstr("kaist (dataset reader)\n\nno parameter table registered"));
  std::filesystem::remove(log);
}

TEST(PluginsCommandTest, AnUnknownTypeFailsWithASuggestion) {
  const auto log = logFile("unknown");
  EXPECT_EQ(runOmnimapper({"plugins", "--describe", "scan_matcher_2"}, log), 1);
  EXPECT_THAT(slurp(log), HasSubstr("unknown type 'scan_matcher_2'; did you mean 'scan_matcher_2d'?"));
  std::filesystem::remove(log);
}

}  // namespace
}  // namespace omnimapper
