// registerBuiltinPlugins: every built-in name is registered once, and an
// unknown name lists the known ones of its category.
#include "omnimapper/plugins/builtin_plugins.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace omnimapper::plugins {
namespace {

using ::testing::HasSubstr;

TEST(BuiltinPluginsTest, RegistersEveryBuiltinOnce) {
  core::PluginRegistry r;
  ASSERT_TRUE(registerBuiltinPlugins(r).ok());
  EXPECT_EQ(r.posePluginTypes(),
            (std::vector<std::string>{"graph_odometry", "imu_preintegration", "lidar_odometry",
                                      "odometry"}));
  EXPECT_EQ(r.measurementPluginTypes(),
            (std::vector<std::string>{"gps", "graph_edges", "icp_3d", "lidar_odometry_between",
                                      "plane_landmarks", "plane_relations", "rgbd_odometry",
                                      "scan_matcher_2d"}));
  EXPECT_EQ(r.outputPluginTypes(),
            (std::vector<std::string>{"graph", "landmarks", "occupancy_grid", "pointcloud_map",
                                      "trajectory", "tsdf_mesh"}));
  EXPECT_EQ(r.datasetReaderTypes(),
            (std::vector<std::string>{"carmen", "csv_log", "euroc", "g2o_graph", "kaist",
                                      "kitti_velodyne", "pcd_sequence", "redwood", "seven_scenes",
                                      "tum_rgbd"}));
  const core::Status again = registerBuiltinPlugins(r);
  ASSERT_FALSE(again.ok());
  EXPECT_THAT(again.message(), HasSubstr("already registered"));
}

TEST(BuiltinPluginsTest, UnknownNamesListTheKnownOnes) {
  core::PluginRegistry r;
  ASSERT_TRUE(registerBuiltinPlugins(r).ok());
  auto out = r.createOutputPlugin("trajectroy", "t", core::ParameterMap());
  ASSERT_FALSE(out.ok());
  EXPECT_THAT(out.error(), HasSubstr("unknown output plugin type 'trajectroy'"));
  EXPECT_THAT(out.error(), HasSubstr("graph landmarks occupancy_grid pointcloud_map trajectory"));
  auto reader = r.createDatasetReader("tum", "dataset", core::ParameterMap());
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.error(), HasSubstr("known types: carmen csv_log euroc g2o_graph kaist "
                                        "kitti_velodyne pcd_sequence redwood seven_scenes tum_rgbd"));
  auto pose = r.createPosePlugin("imu", "imu", core::ParameterMap());
  EXPECT_THAT(pose.error(), HasSubstr("known types: graph_odometry imu_preintegration lidar_odometry odometry"));
}

TEST(BuiltinPluginsTest, FactoryErrorsNameThePluginAndParameter) {
  core::PluginRegistry r;
  ASSERT_TRUE(registerBuiltinPlugins(r).ok());
  core::ParameterMap p("plugins.fix.params");
  p.set("sensors", "gps");
  p.set("sigma", "half a metre", 12);
  auto made = r.createMeasurementPlugin("gps", "fix", p);
  ASSERT_FALSE(made.ok());
  EXPECT_THAT(made.error(),
              HasSubstr("measurement plugin 'fix' (type gps): plugins.fix.params.sigma "
                        "(line 12): expected a double, got string"));
}

}  // namespace
}  // namespace omnimapper::plugins
