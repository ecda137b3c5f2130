// `omnimapper perturb-odometry`: the drift model exactly (noise off), the
// scans untouched, ODOM lines replaced, a seed gives the same bytes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "cli_test_util.h"
#include "omnimapper/io/carmen_log.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

class PerturbOdometry : public testing::ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    // Ten 1 m steps along x, a scan at each, plus raw ODOM lines in between.
    std::ofstream log(dir_ / "in.log");
    log << "# test log\nPARAM robot_front_laser_max 30 0 host 0\n";
    for (int i = 0; i <= 10; ++i) {
      log << "ODOM 5 5 0 0 0 0 " << i << ".5 host " << i << ".5\n";
      log << "FLASER 3 1.5 2.5 3.5 " << i << " 0 0 " << i << " 0 0 " << i + 1 << " host " << i + 1
          << "\n";
    }
  }

  /// Exit code of `omnimapper perturb-odometry dir_/input -o dir_/output args...`;
  /// its output goes to dir_/log.
  int perturb(const std::string& input, const std::string& output,
              const std::vector<std::string>& args, const std::string& log) {
    std::vector<std::string> all = {"perturb-odometry", (dir_ / input).string(), "-o",
                                    (dir_ / output).string()};
    all.insert(all.end(), args.begin(), args.end());
    return runOmnimapper(all, dir_ / log);
  }

  std::vector<io::CarmenMessage> read(const fs::path& p) {
    std::vector<io::CarmenMessage> out;
    std::ifstream in(p);
    std::string line;
    while (std::getline(in, line)) {
      if (io::isCarmenComment(line)) continue;
      auto m = io::parseCarmenLine(line, io::CarmenLaserGeometry{}, "");
      EXPECT_TRUE(m.ok()) << m.error();
      if (m.ok()) out.push_back(*m);
    }
    return out;
  }
};

TEST_F(PerturbOdometry, NoiseFreeDriftFollowsTheModelExactly) {
  ASSERT_EQ(perturb("in.log", "out.log",
                    {"--scale-error", "0.1", "--rotation-scale-error", "0", "--heading-drift",
                     "1.0", "--sigma-translation", "0", "--sigma-rotation", "0"},
                    "run.txt"),
            0)
      << slurp(dir_ / "run.txt");
  const auto msgs = read(dir_ / "out.log");
  std::vector<io::CarmenMessage> scans, odoms;
  std::size_t params = 0;
  for (const auto& m : msgs) {
    if (m.isLaser()) scans.push_back(m);
    if (m.type == io::CarmenMessage::Type::kOdom) odoms.push_back(m);
    if (m.type == io::CarmenMessage::Type::kParam) ++params;
  }
  ASSERT_EQ(scans.size(), 11u);
  EXPECT_EQ(odoms.size(), 11u);  // one per scan; the raw ODOM lines are gone
  EXPECT_EQ(params, 1u);
  // Each step: 1.1 m along the current heading, then +1 degree.
  core::Pose2 expected;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    if (i > 0) expected = expected * core::Pose2(1.1, 0.0, M_PI / 180.0);
    EXPECT_NEAR(scans[i].laser_pose.x(), expected.x(), 1e-6) << i;
    EXPECT_NEAR(scans[i].laser_pose.y(), expected.y(), 1e-6) << i;
    EXPECT_NEAR(scans[i].odom.theta(), expected.theta(), 1e-6) << i;
    EXPECT_EQ(odoms[i].stamp, scans[i].stamp);
    EXPECT_EQ(scans[i].scan.ranges, (std::vector<float>{1.5f, 2.5f, 3.5f}));  // untouched
  }
}

TEST_F(PerturbOdometry, ASeedGivesTheSameBytes) {
  for (const char* name : {"a.log", "b.log"}) {
    ASSERT_EQ(perturb("in.log", name, {"--seed", "7"}, "run.txt"), 0);
  }
  ASSERT_EQ(perturb("in.log", "c.log", {"--seed", "8"}, "run.txt"), 0);
  EXPECT_EQ(slurp(dir_ / "a.log"), slurp(dir_ / "b.log"));
  EXPECT_NE(slurp(dir_ / "a.log"), slurp(dir_ / "c.log"));
}

TEST_F(PerturbOdometry, MalformedLogsAreErrorsNamingTheLine) {
  std::ofstream(dir_ / "bad.log") << "ODOM 0 0 0 0 0 0 1 host 1\nFLASER 3 1 2\n";
  EXPECT_EQ(perturb("bad.log", "x.log", {}, "bad.txt"), 1);
  EXPECT_THAT(slurp(dir_ / "bad.txt"), ::testing::HasSubstr("bad.log:2: FLASER with 3 readings"));
  EXPECT_FALSE(fs::exists(dir_ / "x.log"));
  std::ofstream(dir_ / "noscan.log") << "ODOM 0 0 0 0 0 0 1 host 1\n";
  EXPECT_EQ(perturb("noscan.log", "y.log", {}, "noscan.txt"), 1);
  EXPECT_THAT(slurp(dir_ / "noscan.txt"), ::testing::HasSubstr("no FLASER, RLASER or ROBOTLASER1"));
}

}  // namespace
}  // namespace omnimapper
