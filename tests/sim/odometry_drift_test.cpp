// sim::OdometryDrift and sim::perturbCarmenLog: the drift model exactly with
// the noise off, and the numbers perturb-odometry wrote before the model moved
// into the library (same seed -> same log).
#include "omnimapper/sim/odometry_drift.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

namespace omnimapper::sim {
namespace {

// Ten 1 m steps along x, a scan at each, plus raw ODOM lines in between.
std::string straightLog() {
  std::ostringstream log;
  log << "# test log\nPARAM robot_front_laser_max 30 0 host 0\n";
  for (int i = 0; i <= 10; ++i) {
    log << "ODOM 5 5 0 0 0 0 " << i << ".5 host " << i << ".5\n";
    log << "FLASER 3 1.5 2.5 3.5 " << i << " 0 0 " << i << " 0 0 " << i + 1 << " host " << i + 1
        << "\n";
  }
  return log.str();
}

std::string lastLine(std::string text) {
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text.substr(text.rfind('\n') + 1);
}

TEST(OdometryDriftTest, NoiseFreeDriftFollowsTheModelExactly) {
  OdometryDriftOptions o;
  o.scale_error = 0.1;
  o.rotation_scale_error = 0.0;
  o.heading_drift_deg_per_m = 1.0;
  o.sigma_translation = 0.0;
  o.sigma_rotation_deg = 0.0;
  OdometryDrift drift(o);
  core::Pose2 expected;
  for (int i = 0; i <= 10; ++i) {
    const core::Pose2 q = drift.next(core::Pose2(i, 0.0, 0.0));
    if (i > 0) expected = expected * core::Pose2(1.1, 0.0, M_PI / 180.0);
    EXPECT_NEAR(q.x(), expected.x(), 1e-12) << i;
    EXPECT_NEAR(q.y(), expected.y(), 1e-12) << i;
    EXPECT_NEAR(q.theta(), expected.theta(), 1e-12) << i;
  }
  EXPECT_EQ(drift.steps(), 11u);
  EXPECT_DOUBLE_EQ(drift.pathLength(), 10.0);
  const core::Pose2 end = core::Pose2(10.0, 0.0, 0.0).between(expected);
  EXPECT_NEAR(drift.endError().translation().norm(), end.translation().norm(), 1e-12);
}

TEST(OdometryDriftTest, SameSeedGivesTheLogPerturbOdometryWroteBefore) {
  // `omnimapper perturb-odometry in.log -o out.log --seed 7` before the move.
  OdometryDriftOptions o;
  o.seed = 7;
  auto log = perturbCarmenLog(straightLog(), "in.log", o);
  ASSERT_TRUE(log.ok()) << log.error();
  EXPECT_EQ(log->lasers, 11u);
  EXPECT_EQ(log->replaced_odom, 11u);
  EXPECT_DOUBLE_EQ(log->path_m, 10.0);
  EXPECT_EQ(lastLine(log->text),
            "FLASER 3 1.5 2.5 3.5 10.1047473 0.222372042 0.050390686 10.1047473 0.222372042 "
            "0.050390686 11 host 11");
  EXPECT_NE(log->text.find("ODOM 9.10239924 0.190345913 0.0431278316 0 0 0 10 host 10\n"),
            std::string::npos);
  EXPECT_EQ(log->text.rfind("# omnimapper perturb-odometry in.log --seed 7 ", 0), 0u);
  EXPECT_NEAR(log->end_error.translation().norm(), 0.245807, 1e-6);
  EXPECT_NEAR(std::abs(log->end_error.theta()) * 180.0 / M_PI, 2.88717, 1e-5);
  auto again = perturbCarmenLog(straightLog(), "in.log", o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->text, log->text);
}

TEST(OdometryDriftTest, LogsWithoutLasersAndMalformedLinesAreReported) {
  auto none = perturbCarmenLog("ODOM 0 0 0 0 0 0 1 host 1\n", "odom.log", OdometryDriftOptions());
  ASSERT_TRUE(none.ok()) << none.error();
  EXPECT_EQ(none->lasers, 0u);
  EXPECT_EQ(none->replaced_odom, 1u);
  auto bad = perturbCarmenLog("ODOM 0 0 0 0 0 0 1 host 1\nFLASER 3 1 2\n", "bad.log",
                              OdometryDriftOptions());
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().find("bad.log:2: "), std::string::npos) << bad.error();
  OdometryDriftOptions negative;
  negative.sigma_translation = -1.0;
  EXPECT_FALSE(perturbCarmenLog(straightLog(), "in.log", negative).ok());
}

}  // namespace
}  // namespace omnimapper::sim
