// Tests of omnimapper/eval/relation_error.h: the .relations reader (layout,
// comments, malformed lines), the roll-pitch-yaw convention, and the error of
// exact and perturbed relations, with nearest and interpolated lookup.
#include "omnimapper/eval/relation_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "omnimapper/eval/evaluation.h"
#include "synthetic.h"
#include "test_data.h"

namespace omnimapper::eval {
namespace {

// A planar loop with turns, 10 Hz.
core::Trajectory planarPath() {
  core::Trajectory t;
  for (int i = 0; i < 40; ++i) {
    const double yaw = 0.1 * i;
    (void)t.append(core::Timestamp(100000000LL * i),
                   core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())),
                               Eigen::Vector3d(std::cos(yaw) * 5, std::sin(yaw) * 5, 0)));
  }
  return t;
}

std::string relationLine(const core::Trajectory& t, std::size_t i, std::size_t j, double dx = 0) {
  const core::Pose3 d = t.pose(i).between(t.pose(j));
  const Eigen::Vector3d e = d.rotationMatrix().eulerAngles(2, 1, 0);  // yaw, pitch, roll
  char buf[256];
  std::snprintf(buf, sizeof(buf), "%.9f %.9f %.17g %.17g %.17g %.17g %.17g %.17g\n",
                t.stamp(i).toSeconds(), t.stamp(j).toSeconds(), d.translation().x() + dx,
                d.translation().y(), d.translation().z(), e(2), e(1), e(0));
  return buf;
}

TEST(RelationsReaderTest, LayoutAndErrors) {
  auto r =
      parseRelations("# t1 t2 x y z roll pitch yaw\n\n1.5 2.5 1 2 3 0.1 0.2 0.3\n", "a.relations");
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->size(), 1u);
  EXPECT_EQ((*r)[0].t1, core::Timestamp(1500000000));
  EXPECT_EQ((*r)[0].line, 3u);
  EXPECT_TRUE((*r)[0].T_1_2.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  const Eigen::Matrix3d expected = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                                       .toRotationMatrix();
  EXPECT_TRUE((*r)[0].T_1_2.rotationMatrix().isApprox(expected, 1e-12));

  auto bad = parseRelations("1 2 0 0 0 0 0\n", "b.relations");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("b.relations:1:"), std::string::npos) << bad.error();
  EXPECT_NE(bad.error().find("8 numbers"), std::string::npos);
  auto nan = parseRelations("1 2 0 nan 0 0 0 0\n", "c.relations");
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.error().find("y is 'nan'"), std::string::npos) << nan.error();
  EXPECT_FALSE(parseRelations("# nothing\n", "d.relations").ok());
  EXPECT_FALSE(readRelations(omnimapper::testing::scratchDir("rel_missing") / "x.relations").ok());
}

TEST(RelationErrorTest, ExactRelationsGiveZeroAndPerturbedGiveTheOffset) {
  const core::Trajectory t = planarPath();
  std::string text;
  for (std::size_t i = 0; i + 5 < t.size(); i += 5) text += relationLine(t, i, i + 5);
  const auto dir = omnimapper::testing::scratchDir("rel_exact");
  std::ofstream(dir / "t.relations") << text;
  auto rel = readRelations(dir / "t.relations");
  ASSERT_TRUE(rel.ok()) << rel.error();
  auto r = computeRelationError(t, *rel);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->used, rel->size());
  EXPECT_EQ(r->missing, 0u);
  EXPECT_LT(r->translation.max, 1e-9);
  EXPECT_LT(r->rotation_deg.max, 1e-7);

  // Shifting every reference by 0.1 m along its own x gives an error of exactly that size.
  std::string shifted;
  for (std::size_t i = 0; i + 5 < t.size(); i += 5) shifted += relationLine(t, i, i + 5, 0.1);
  auto rs = computeRelationError(t, *parseRelations(shifted, "s"));
  ASSERT_TRUE(rs.ok());
  EXPECT_NEAR(rs->translation.mean, 0.1, 1e-9);
  EXPECT_NEAR(rs->translation.std, 0.0, 1e-9);
  EXPECT_NEAR(rs->translation_squared.mean, 0.01, 1e-9);
}

TEST(RelationErrorTest, MissingPosesAndInterpolation) {
  const core::Trajectory t = planarPath();  // 0 .. 3.9 s
  // One relation between stamps that are not poses (0.05 s, 0.55 s), one outside.
  const std::string text = "0.05 0.55 1 0 0 0 0 0\n10 11 1 0 0 0 0 0\n";
  auto rel = parseRelations(text, "m");
  ASSERT_TRUE(rel.ok());
  EXPECT_FALSE(computeRelationError(t, *rel).ok());  // nothing within 10 ms
  RelationErrorOptions o;
  o.interpolate = true;
  auto r = computeRelationError(t, *rel, o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->used, 1u);
  EXPECT_EQ(r->missing, 1u);
  o.fail_on_missing = true;
  auto strict = computeRelationError(t, *rel, o);
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().find("line 2"), std::string::npos) << strict.error();
}

// Issue 13: the relations use one clock (ipc) and the trajectory another, 70 s
// apart; --offset must bring them together in relations mode too.
TEST(RelationErrorTest, OffsetShiftsTheTrajectoryStamps) {
  const core::Trajectory t = planarPath();  // 0 .. 3.9 s
  // The same relations on a clock 70.5 s ahead of the trajectory's.
  std::string text;
  for (std::size_t i = 0; i + 5 < t.size(); i += 5) {
    std::string line = relationLine(t, i, i + 5);
    double t1 = 0, t2 = 0;
    int used = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf%n", &t1, &t2, &used), 2);
    char head[64];
    std::snprintf(head, sizeof(head), "%.9f %.9f", t1 + 70.5, t2 + 70.5);
    text += head + line.substr(static_cast<std::size_t>(used));
  }
  auto rel = parseRelations(text, "o.relations");
  ASSERT_TRUE(rel.ok()) << rel.error();
  auto none = computeRelationError(t, *rel);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("time offset"), std::string::npos) << none.error();
  RelationErrorOptions o;
  o.offset_s = 70.5;
  auto r = computeRelationError(t, *rel, o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->used, rel->size());
  EXPECT_LT(r->translation.max, 1e-9);
  o.offset_s = 70.45;  // half a pose period off: no pose within max_diff (10 ms)
  EXPECT_FALSE(computeRelationError(t, *rel, o).ok());
  o.offset_s = std::nan("");
  EXPECT_FALSE(computeRelationError(t, *rel, o).ok());
}

TEST(RelationErrorTest, ReportPrintsThePublishedFormat) {
  const core::Trajectory t = planarPath();
  std::string text;
  for (std::size_t i = 0; i + 5 < t.size(); i += 5) text += relationLine(t, i, i + 5, 0.1);
  auto r = computeRelationError(t, *parseRelations(text, "p"));
  ASSERT_TRUE(r.ok()) << r.error();
  const std::string report = formatReport(*r);
  EXPECT_NE(report.find("published format"), std::string::npos) << report;
  EXPECT_NE(report.find("abs 0.1000 +- 0.0000 m   squared 0.0100 +- 0.0000 m^2"),
            std::string::npos)
      << report;
  EXPECT_NE(report.find("rotation     abs 0.000 +- 0.000 deg"), std::string::npos) << report;
}

}  // namespace
}  // namespace omnimapper::eval
