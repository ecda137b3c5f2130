// TrajectoryOutput and GraphOutput on a snapshot of a small 2D map: TUM and
// KITTI files read back to the estimates; g2o holds the between factors and
// reads back; dot and JSON come from the HighLevelGraph; parameters checked.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "ceres_mapper.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/io/graph_file.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/graph_output.h"
#include "omnimapper/plugins/trajectory_output.h"
#include "test_data.h"
#include "text_file_util.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;
using ::testing::HasSubstr;

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

class Straight : public core::PosePlugin {
 public:
  std::string name() const override { return "odom"; }
  core::RelativeMotion relativePose(Timestamp t0, Timestamp t1) const override {
    return core::RelativeMotion::available(core::Pose2(core::secondsBetween(t0, t1), 0, 0.1),
                                           Eigen::Matrix3d::Identity() * 0.01);
  }
};

// Five poses on a gentle curve, one GPS fix (a factor g2o cannot hold).
std::shared_ptr<const core::MapSnapshot> makeSnapshot() {
  core::MapperOptions o;
  o.dimension = 2;
  o.anchor = core::AnchorMode::kConstant;
  auto mapper = testing::makeCeresMapper(o);
  mapper->addPoseSource(std::make_shared<Straight>());
  for (int k = 0; k < 5; ++k) mapper->getSymbolAtTime(sec(k));
  const core::Key k4 = *mapper->findSymbolAtTime(sec(4));
  core::FactorMetadata meta;
  meta.plugin = "gps";
  EXPECT_TRUE(mapper
                  ->addFactor(std::make_shared<core::PositionFactor2>(
                                  k4, Eigen::Vector2d(4.0, 0.5), Eigen::Vector2d::Zero(),
                                  *core::NoiseModel::isotropic(2, 0.5)),
                              meta)
                  .ok());
  EXPECT_TRUE(mapper->finish().ok());
  return mapper->latestSnapshot();
}

using omnimapper::testing::slurp;

TEST(TrajectoryOutputTest, WritesTumAndKittiThatReadBack) {
  const auto snapshot = makeSnapshot();
  ASSERT_TRUE(snapshot);
  const auto dir = testing::scratchDir("trajectory_output");
  core::ParameterMap p("output.plugins.traj.params");
  p.set("output_dir", dir.string());
  p.set("formats", "tum,kitti");
  p.set("basename", "run");
  auto options = TrajectoryOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  TrajectoryOutput out("traj", *options);
  ASSERT_TRUE(out.onUpdate(*snapshot).ok());  // write_on_update is off: nothing yet
  EXPECT_FALSE(std::filesystem::exists(dir / "run.tum"));
  ASSERT_TRUE(out.onFinish(*snapshot).ok());

  auto tum = io::readTrajectory(dir / "run.tum");
  ASSERT_TRUE(tum.ok()) << tum.error();
  ASSERT_EQ(tum->size(), 5u);
  for (std::size_t i = 0; i < tum->size(); ++i) {
    const core::Key key = snapshot->trajectory.at(tum->stamp(i));
    const core::Pose2 est = snapshot->estimates.pose2(key);
    EXPECT_NEAR(tum->pose(i).translation().x(), est.x(), 1e-12);
    EXPECT_NEAR(tum->pose(i).translation().y(), est.y(), 1e-12);
    EXPECT_NEAR(tum->pose(i).translation().z(), 0.0, 1e-15);
  }
  io::TrajectoryReadOptions ko;
  ko.format = io::TrajectoryFormat::kKitti;
  ko.kitti_times = dir / "run.times.txt";
  auto kitti = io::readTrajectory(dir / "run.kitti", ko);
  ASSERT_TRUE(kitti.ok()) << kitti.error();
  ASSERT_EQ(kitti->size(), 5u);
  EXPECT_EQ(kitti->stamp(3), sec(3));
  EXPECT_TRUE(kitti->pose(3).isApprox(tum->pose(3), 1e-9));
  // No temporary files left behind.
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(GraphOutputTest, WritesG2oDotAndJson) {
  const auto snapshot = makeSnapshot();
  const auto dir = testing::scratchDir("graph_output");
  core::ParameterMap p("output.plugins.graph.params");
  p.set("output_dir", dir.string());
  auto options = GraphOutput::optionsFrom(p);
  ASSERT_TRUE(options.ok()) << options.error();
  GraphOutput out("graph", *options);
  ASSERT_TRUE(out.onFinish(*snapshot).ok());

  std::size_t skipped = 0;
  const core::PoseGraph direct = GraphOutput::poseGraphOf(*snapshot, &skipped);
  EXPECT_EQ(direct.edges.size(), 4u);  // the odometry chain
  EXPECT_EQ(skipped, 1u);              // the GPS fix
  EXPECT_EQ(direct.fixed.size(), 1u);  // anchor: constant

  auto g2o = io::readGraphFile(dir / "graph.g2o");
  ASSERT_TRUE(g2o.ok()) << g2o.error();
  EXPECT_EQ(g2o->dimension, 2);
  EXPECT_EQ(g2o->edges.size(), 4u);
  EXPECT_EQ(g2o->initial.size(), 5u);
  EXPECT_EQ(g2o->fixed.size(), 1u);
  EXPECT_NEAR(g2o->edges[0].information(0, 0), 100.0, 1e-9);  // covariance 0.01
  // chi2 of the written graph at the written estimates equals the snapshot's
  // between part (the GPS term is not in the file).
  EXPECT_NEAR(g2o->chi2(g2o->initial), direct.chi2(direct.initial), 1e-9);

  EXPECT_THAT(slurp(dir / "graph.dot"), HasSubstr("graph"));
  const std::string json = slurp(dir / "graph.json");
  EXPECT_THAT(json, HasSubstr("\"vertices\""));
  EXPECT_THAT(json, HasSubstr("\"gps\""));
}

TEST(OutputPluginsTest, ParametersAreChecked) {
  core::ParameterMap p("output.plugins.traj.params");
  p.set("formats", "tum,g2o", 3);
  EXPECT_THAT(TrajectoryOutput::optionsFrom(p).error(),
              HasSubstr("output.plugins.traj.params.formats (line 3): unknown format 'g2o'"));
  core::ParameterMap q("output.plugins.graph.params");
  q.set("basename", "a/b", 4);
  EXPECT_THAT(GraphOutput::optionsFrom(q).error(), HasSubstr("must be a plain file name"));
  core::ParameterMap r("output.plugins.graph.params");
  r.set("write_on_updat", true, 5);
  EXPECT_THAT(GraphOutput::optionsFrom(r).error(), HasSubstr("did you mean 'write_on_update'?"));
  // An unwritable folder is an error naming the path.
  core::ParameterMap w("output.plugins.traj.params");
  w.set("output_dir", "/nonexistent/out");
  TrajectoryOutput out("traj", *TrajectoryOutput::optionsFrom(w));
  const auto snapshot = makeSnapshot();
  EXPECT_THAT(out.onFinish(*snapshot).message(), HasSubstr("/nonexistent/out/trajectory.tum"));
}

}  // namespace
}  // namespace omnimapper::plugins
