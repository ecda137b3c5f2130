// Plugins against the test-only FakeMapperContext (tests/plugin_test_context.h):
// what they ask of the mapper and what they hand over, with no Mapper, no
// backend and no Ceres linked (this target links the plugin libraries only).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "numeric_element.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/plugins/gps_plugin.h"
#include "omnimapper/plugins/odometry_plugin.h"
#include "omnimapper/plugins/rgbd_odometry.h"
#include "omnimapper/plugins/scan_matcher_2d.h"
#include "plugin_test_context.h"

namespace omnimapper::plugins {
namespace {

using ::testing::HasSubstr;
using test::FakeMapperContext;

core::Timestamp sec(double s) { return core::Timestamp::fromSeconds(s); }

using omnimapper::testing::numericElement;

TEST(PluginContextTest, GpsAddsOnePositionFactorPerFixOnThePoseAtItsStamp) {
  FakeMapperContext context(2);
  context.frames().setStatic("gps", core::Pose2(0.5, 0.0, 0.0));
  core::ParameterMap p("plugins.gps.params");
  p.set("sensors", "gps");
  p.set("sigma", 0.5);
  auto options = GpsPlugin::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  auto gps = GpsPlugin::create("fix", *options);
  ASSERT_TRUE(gps.ok()) << gps.error();
  ASSERT_TRUE((*gps)->start(context).ok());
  ASSERT_TRUE((*gps)->process(numericElement(7, 1.0, "gps", {"x", "y"}, {3.0, 4.0})).ok());
  ASSERT_TRUE((*gps)->process(numericElement(8, 2.0, "gps", {"x", "y"}, {5.0, 4.0})).ok());

  const auto poses = context.poses();
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_EQ(poses.at(sec(1.0)), core::X(0));
  EXPECT_EQ(poses.at(sec(2.0)), core::X(1));
  const auto factors = context.factors();
  ASSERT_EQ(factors.size(), 2u);
  EXPECT_EQ(factors[0].factor->typeName(), "Position2");
  EXPECT_EQ(factors[0].factor->keys(), std::vector<core::Key>{core::X(0)});
  EXPECT_EQ(factors[1].factor->keys(), std::vector<core::Key>{core::X(1)});
  EXPECT_EQ(factors[0].metadata.plugin, "fix");
  EXPECT_EQ(factors[0].metadata.source_elements, std::vector<core::ElementId>{7});
  EXPECT_TRUE(factors[0].metadata.time && factors[0].metadata.time->isInstant());
}

TEST(PluginContextTest, GpsChecksTheContextsDimension) {
  FakeMapperContext context(3);
  core::ParameterMap p("plugins.gps.params");
  p.set("sensors", "gps");
  auto gps = GpsPlugin::create("gps", *GpsPlugin::optionsFrom(p));
  ASSERT_TRUE(gps.ok());
  ASSERT_TRUE((*gps)->start(context).ok());
  EXPECT_THAT((*gps)->process(numericElement(1, 0.0, "gps", {"x", "y"}, {1, 2})).message(),
              HasSubstr("a 3D map needs columns x,y,z"));
  EXPECT_TRUE(context.factors().empty());
}

TEST(PluginContextTest, OdometryCreatesAPoseEveryPeriodAndAnswersInTheContextsDimension) {
  FakeMapperContext context(2);
  core::ParameterMap p("plugins.odom.params");
  p.set("sensors", "odom");
  p.set("pose_period", 1.0);
  auto odometry = OdometryPlugin::create("odom", *OdometryPlugin::optionsFrom(p));
  ASSERT_TRUE(odometry.ok()) << odometry.error();
  ASSERT_TRUE((*odometry)->start(context).ok());
  for (int k = 0; k <= 6; ++k) {
    const double t = 0.5 * k;
    ASSERT_TRUE((*odometry)
                    ->process(numericElement(k, t, "odom", {"x", "y", "theta"}, {t, 0.0, 0.0}))
                    .ok());
  }
  const auto poses = context.poses();
  ASSERT_EQ(poses.size(), 4u);  // t = 0, 1, 2, 3
  for (double t : {0.0, 1.0, 2.0, 3.0}) EXPECT_EQ(poses.count(sec(t)), 1u) << t;

  const core::RelativeMotion m = (*odometry)->relativePose(sec(1.0), sec(2.0));
  ASSERT_TRUE(m.isAvailable());
  ASSERT_EQ(m.T_b0_b1.type().kind, core::VariableKind::kPose2);
  EXPECT_NEAR(m.T_b0_b1.pose2().x(), 1.0, 1e-12);
  EXPECT_EQ(m.covariance.rows(), 3);
}

// Plugin `name` on its one sensor of the same name refuses to start on a
// context of `dimension`, saying `message`.
template <typename Plugin, typename Options>
void expectStartRefused(const std::string& name, int dimension, const std::string& message) {
  Options o;
  o.sensors = {name};
  auto plugin = Plugin::create(name, o);
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  FakeMapperContext context(dimension);
  EXPECT_THAT((*plugin)->start(context).message(), HasSubstr(message));
}

TEST(PluginContextTest, FrontEndsRefuseAContextOfTheWrongDimension) {
  expectStartRefused<ScanMatcher2dPlugin, ScanMatcher2dOptions>("laser", 3, "needs a 2D map");
  expectStartRefused<RgbdOdometryPlugin, RgbdOdometryOptions>("rgbd", 2, "needs a 3D map");
}

TEST(PluginContextTest, OptionsMadeInCodeAreRangeCheckedByTheSchema) {
  ScanMatcher2dOptions o;
  o.sensors = {"laser"};
  o.loop_min_score = 1.5;
  EXPECT_THAT(ScanMatcher2dPlugin::create("laser", o).error(),
              HasSubstr("scan_matcher_2d: loop_min_score = 1.5 is out of range [0, 1]"));
  RgbdOdometryOptions r;
  r.sensors = {"rgbd"};
  r.stride = 0;
  EXPECT_THAT(RgbdOdometryPlugin::create("rgbd", r).error(),
              HasSubstr("rgbd_odometry: stride = 0 is out of range [1, 1000]"));
}

}  // namespace
}  // namespace omnimapper::plugins
