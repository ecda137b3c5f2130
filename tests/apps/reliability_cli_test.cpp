// Issue 14, part 1: the reproductions that live in the command line (flags,
// exit codes, signals), run on the real omnimapper binary with data generated
// here. The library-level cases are in tests/runner/reliability_test.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "cli_test_util.h"
#include "test_data.h"

extern char** environ;

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using omnimapper::testing::runOmnimapper;
using omnimapper::testing::slurp;
using ::testing::HasSubstr;
using ::testing::Not;

class Reliability : public ::testing::Test {
 protected:
  // One folder per process: ctest runs the tests of this suite in parallel processes.
  static fs::path root() { return root_; }
  // One simulated office log for the whole suite.
  static void SetUpTestSuite() {
    root_ = omnimapper::testing::freshTempDir("test_rel_cli");
    ASSERT_EQ(runOmnimapper({"simulate", "--duration", "40", "-o", (root() / "sim").string()},
                            root() / "simulate.log"),
              0)
        << slurp(root() / "simulate.log");
  }
  static fs::path simLog() { return root() / "sim" / "carmen" / "sim.log"; }
  static fs::path config(const std::string& name, const std::string& clock) {
    const fs::path path = root() / (name + ".yaml");
    std::ofstream(path) << "dataset:\n  type: carmen\n  path: " << simLog().string()
                        << "\n  params: {sensors: \"flaser,flaser_odom\"}\n"
                           "plugins:\n  - {type: odometry, name: odom, sensors: [flaser_odom]}\n"
                           "  - {type: scan_matcher_2d, name: laser, sensors: [flaser]}\n"
                           "mapper: {dimension: 2}\nbackend: {mode: sliding}\nclock: "
                        << clock << "\noutput:\n  dir: " << (root() / ("out_" + name)).string()
                        << "\n  plugins:\n    - {type: trajectory, name: trajectory}\n";
    return path;
  }
  static inline fs::path root_;
};

// SIGTERM (a service manager's stop, `kill`) finishes like Ctrl-C: every
// output and the manifest are written, exit 143 (128 + SIGTERM).
TEST_F(Reliability, SigtermBehavesLikeSigint) {
  const fs::path cfg = config("sigterm", "{rate: 2.0}");
  const fs::path log = root() / "sigterm.log";
  const omnimapper::testing::SignalledRun r = omnimapper::testing::runThenSignal(
      cfg, log, SIGTERM, std::chrono::seconds(30), std::chrono::seconds(60));
  ASSERT_TRUE(r.stopped()) << "SIGTERM: " << r.problem() << "\n" << slurp(log);
  const int status = r.status;
  ASSERT_TRUE(WIFEXITED(status)) << "ended by signal " << WTERMSIG(status) << "\n" << slurp(log);
  EXPECT_EQ(WEXITSTATUS(status), 143) << slurp(log);
  EXPECT_THAT(slurp(log), HasSubstr("interrupted"));
  EXPECT_TRUE(fs::exists(root() / "out_sigterm" / "trajectory.tum"));
  EXPECT_THAT(slurp(root() / "out_sigterm" / "manifest.txt"), HasSubstr("\ttrajectory.tum\n"));
}

TEST_F(Reliability, PerturbOdometryNonFiniteOptionsNameTheFlag) {
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--scale-error", "nan"}, {"--heading-drift", "inf"}, {"--scale-error", "1e308"}}) {
    SCOPED_TRACE(flag + " " + value);
    const fs::path out = root() / "perturbed.log";
    fs::remove(out);
    const int rc =
        runOmnimapper({"perturb-odometry", simLog().string(), "-o", out.string(), flag, value},
                      root() / "perturb.log");
    EXPECT_NE(rc, 0);
    EXPECT_NE(rc, -1);  // an exit, not a signal
    EXPECT_THAT(slurp(root() / "perturb.log"), HasSubstr(flag));
    EXPECT_FALSE(fs::exists(out));
  }
}

TEST_F(Reliability, OptimizeAbsurdVertexIsAFileLineError) {
  const fs::path g2o = root() / "big.g2o";
  std::ofstream(g2o)
      << "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1e308 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n";
  EXPECT_EQ(runOmnimapper({"optimize", g2o.string(), "--json"}, root() / "optimize.log"), 1);
  const std::string out = slurp(root() / "optimize.log");
  EXPECT_THAT(out, HasSubstr("big.g2o:2: VERTEX_SE2 field 'x' is 1e+308"));
  EXPECT_THAT(out, Not(HasSubstr("inf")));
}

TEST_F(Reliability, SimulateEmptySensorsFlagIsAnError) {
  EXPECT_EQ(runOmnimapper({"simulate", "--sensors", "", "-o", (root() / "empty").string()},
                          root() / "empty.log"),
            2);
  EXPECT_THAT(slurp(root() / "empty.log"), HasSubstr("names no sensor"));
  EXPECT_FALSE(fs::exists(root() / "empty" / "carmen"));
}

TEST_F(Reliability, SimulateDayLongRunIsRefusedUpFront) {
  EXPECT_EQ(runOmnimapper({"simulate", "--duration", "86400", "-o", (root() / "day").string()},
                          root() / "day.log"),
            1);
  EXPECT_THAT(slurp(root() / "day.log"), HasSubstr("--max-output-mb"));
}

TEST_F(Reliability, GenerateGraphAboveTheAdvertisedMaximumIsAnError) {
  const int rc =
      runOmnimapper({"generate-graph", "--poses", "10000000", "-o", (root() / "huge.g2o").string()},
                    root() / "huge.log");
  EXPECT_NE(rc, 0);
  EXPECT_NE(rc, -1);
  EXPECT_THAT(slurp(root() / "huge.log"), HasSubstr("--poses"));
  EXPECT_FALSE(fs::exists(root() / "huge.g2o"));
}

}  // namespace
}  // namespace omnimapper
