// GpsPlugin: the position factor it adds (measurement, sigma from config or
// per fix, lever arm from the extrinsic or a parameter), the optimum it pulls
// the pose to, 3D fixes, skipping, and its errors.
#include "omnimapper/plugins/gps_plugin.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "ceres_mapper.h"
#include "numeric_element.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/io/numeric_record.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;
using ::testing::HasSubstr;

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

core::Element fix(core::ElementId id, double t, const std::vector<std::string>& names,
                  const std::vector<double>& values) {
  return omnimapper::testing::numericElement(id, t, "gps", names, values);
}

// A mapper whose anchor holds the heading (tight) but not the position (loose),
// so a single fix decides where the pose goes.
std::unique_ptr<core::Mapper> makeMapper(int dimension, const core::Pose2& initial2 = {}) {
  core::MapperOptions o;
  o.dimension = dimension;
  o.anchor_sigma_translation = 1e3;
  o.anchor_sigma_rotation = 1e-6;
  o.initial_pose2 = initial2;
  return testing::makeCeresMapper(o);
}

std::unique_ptr<GpsPlugin> makeGps(const core::ParameterMap& p) {
  auto options = GpsPlugin::optionsFrom(p);
  EXPECT_TRUE(options.ok()) << options.error();
  auto plugin = GpsPlugin::create("gps", *options);
  EXPECT_TRUE(plugin.ok()) << plugin.error();
  return std::move(plugin).value();
}

// sensors [gps], `sigma`, and the other numeric parameters `numbers`.
core::ParameterMap params(double sigma,
                          std::initializer_list<std::pair<const char*, double>> numbers = {}) {
  core::ParameterMap p("plugins.gps.params");
  p.set("sensors", "gps");
  p.set("sigma", sigma);
  for (const auto& [key, value] : numbers) p.set(key, value);
  return p;
}

// A plugin made from `p`, started on `mapper` (null, and a test failure, when it does not start).
std::unique_ptr<GpsPlugin> startGps(core::Mapper& mapper, const core::ParameterMap& p) {
  auto gps = makeGps(p);
  const core::Status started = gps->start(mapper);
  EXPECT_TRUE(started.ok()) << started.message();
  return started.ok() ? std::move(gps) : nullptr;
}

TEST(GpsPluginTest, FactorUsesTheExtrinsicLeverArmAndMovesThePoseUnderTheAntenna) {
  auto mapper = makeMapper(2, core::Pose2(0.0, 0.0, M_PI / 2));
  mapper->sensorFrames().setStatic("gps", core::Pose2(0.5, 0.0, 0.0));  // antenna 0.5 m ahead
  auto gps = startGps(*mapper, params(0.5));
  ASSERT_TRUE(gps);
  ASSERT_TRUE(gps->process(fix(7, 1.0, {"x", "y"}, {3.0, 4.0})).ok());
  auto r = mapper->finish();
  ASSERT_TRUE(r.ok()) << r.error();
  const auto key = mapper->findSymbolAtTime(sec(1.0));
  ASSERT_TRUE(key.has_value());
  const core::Pose2 pose = mapper->estimate(*key)->pose2();
  // Heading pi/2: the antenna 0.5 m ahead is 0.5 m up in y.
  EXPECT_NEAR(pose.x(), 3.0, 1e-4);
  EXPECT_NEAR(pose.y(), 3.5, 1e-4);

  const auto edges = mapper->graph().edgesOfPlugin("gps");
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0]->factor_type, "Position2");
  EXPECT_TRUE(edges[0]->measurement.isApprox(Eigen::Vector2d(3.0, 4.0)));
  EXPECT_NEAR(edges[0]->covariance(0, 0), 0.25, 1e-12);
  EXPECT_EQ(edges[0]->source_elements, std::vector<core::ElementId>{7});
  EXPECT_TRUE(edges[0]->time.isInstant());
  EXPECT_TRUE(mapper->hasFactorsFor(7));
}

TEST(GpsPluginTest, PerFixSigmaAndExplicitLeverArmWin) {
  auto mapper = makeMapper(2);
  mapper->sensorFrames().setStatic("gps", core::Pose2(9.0, 9.0, 0.0));  // overridden below
  core::ParameterMap p = params(2.0);
  p.set("lever_arm", std::vector<double>{0.0, 1.0});
  p.set("origin", std::vector<double>{100.0, 200.0});
  auto gps = startGps(*mapper, p);
  ASSERT_TRUE(gps);
  ASSERT_TRUE(gps->process(fix(1, 0.0, {"x", "y", "sigma"}, {103.0, 204.0, 0.1})).ok());
  ASSERT_TRUE(
      gps->process(fix(2, 1.0, {"x", "y", "sigma_x", "sigma_y"}, {103.0, 204.0, 0.3, 0.4})).ok());
  ASSERT_TRUE(mapper->finish().ok());
  const auto edges = mapper->graph().edgesOfPlugin("gps");
  ASSERT_EQ(edges.size(), 2u);
  EXPECT_TRUE(edges[0]->measurement.isApprox(Eigen::Vector2d(3.0, 4.0)));  // origin subtracted
  EXPECT_NEAR(edges[0]->covariance(0, 0), 0.01, 1e-12);
  EXPECT_NEAR(edges[0]->covariance(1, 1), 0.01, 1e-12);
  EXPECT_NEAR(edges[1]->covariance(0, 0), 0.09, 1e-12);
  EXPECT_NEAR(edges[1]->covariance(1, 1), 0.16, 1e-12);
  // Heading 0, lever (0, 1): the pose sits 1 m below the antenna.
  const core::Pose2 pose = mapper->estimate(*mapper->findSymbolAtTime(sec(0.0)))->pose2();
  EXPECT_NEAR(pose.x(), 3.0, 1e-4);
  EXPECT_NEAR(pose.y(), 3.0, 1e-4);
}

TEST(GpsPluginTest, ThreeDimensionalFixesNeedZ) {
  auto mapper = makeMapper(3);
  auto gps = startGps(*mapper, params(1.0, {{"sigma_z", 3.0}}));
  ASSERT_TRUE(gps);
  EXPECT_THAT(gps->process(fix(1, 0.0, {"x", "y"}, {1, 2})).message(),
              HasSubstr("a 3D map needs columns x,y,z"));
  ASSERT_TRUE(gps->process(fix(2, 0.0, {"x", "y", "z"}, {1, 2, 3})).ok());
  ASSERT_TRUE(mapper->finish().ok());
  const auto edges = mapper->graph().edgesOfPlugin("gps");
  ASSERT_EQ(edges.size(), 1u);
  EXPECT_EQ(edges[0]->factor_type, "Position3");
  EXPECT_NEAR(edges[0]->covariance(2, 2), 9.0, 1e-12);
  EXPECT_NEAR(edges[0]->covariance(0, 0), 1.0, 1e-12);
}

TEST(GpsPluginTest, MinIntervalSkipsDenseFixes) {
  auto mapper = makeMapper(2);
  auto gps = startGps(*mapper, params(1.0, {{"min_interval", 0.9}}));
  ASSERT_TRUE(gps);
  for (int k = 0; k < 10; ++k) ASSERT_TRUE(gps->process(fix(k, 0.25 * k, {"x", "y"}, {0, 0})).ok());
  EXPECT_EQ(gps->fixesUsed(), 3u);  // 0, 1.0, 2.0
  EXPECT_EQ(gps->fixesSkipped(), 7u);
}

TEST(GpsPluginTest, Errors) {
  core::ParameterMap none("plugins.gps.params");
  EXPECT_THAT(GpsPlugin::optionsFrom(none).error(), HasSubstr("no sensors"));
  core::ParameterMap bad = params(1.0);
  bad.set("sigma", 0.0, 8);
  EXPECT_THAT(GpsPlugin::optionsFrom(bad).error(),
              HasSubstr("plugins.gps.params.sigma (line 8): 0 is out of range (0, 1e+06] m"));
  core::ParameterMap lever = params(1.0);
  lever.set("lever_arm", std::vector<double>{1.0}, 9);
  EXPECT_THAT(GpsPlugin::optionsFrom(lever).error(),
              HasSubstr("lever_arm (line 9): expected 2 or 3 numbers"));
  core::ParameterMap robust = params(1.0);
  robust.set("robust", "hubber:1", 10);
  EXPECT_THAT(GpsPlugin::optionsFrom(robust).error(), HasSubstr("robust (line 10)"));
  core::ParameterMap typo = params(1.0);
  typo.set("sigma_zz", 1.0, 11);
  EXPECT_THAT(GpsPlugin::optionsFrom(typo).error(), HasSubstr("did you mean 'sigma_z'?"));

  auto gps = makeGps(params(1.0));
  EXPECT_THAT(gps->process(fix(1, 0, {"x", "y"}, {0, 0})).message(), HasSubstr("before start"));
  auto mapper = makeMapper(2);
  ASSERT_TRUE(gps->start(*mapper).ok());
  core::Element empty;
  empty.sensor = "gps";
  EXPECT_THAT(gps->process(empty).message(), HasSubstr("no numeric record"));
  EXPECT_THAT(gps->process(fix(2, 0, {"x", "y", "sigma"}, {0, 0, -1})).message(),
              HasSubstr("sigma must be > 0"));
}

}  // namespace
}  // namespace omnimapper::plugins
