// Tests of omnimapper/io/trajectory_file.h on small fixtures written here:
// every reader (TUM, KITTI + times, EuRoC, CARMEN plain and gzip, g2o), format
// detection, exact seconds parsing, the CARMEN equal-stamp rule, the order
// policies, the malformed cases (wrong column count, NaN, bad quaternion or
// rotation, unsorted, duplicates, missing file) and writer round trips.
#include "omnimapper/io/trajectory_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>
#include <string>

#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::io {
namespace {

using core::Timestamp;
using core::Trajectory;
using omnimapper::testing::scratchDir;

void writeText(const std::filesystem::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

using omnimapper::testing::writeGzip;

// Asserts failure and that the message contains every fragment.
template <typename T>
void expectError(const core::Result<T>& r, std::initializer_list<const char*> fragments) {
  ASSERT_FALSE(r.ok());
  for (const char* f : fragments) {
    EXPECT_NE(r.error().find(f), std::string::npos) << "'" << f << "' not in: " << r.error();
  }
}

// parseTrajectory(text, name) with the format left to detection, which must
// find `format`: the trajectory (empty, and a test failure, on an error).
core::Trajectory parseDetected(const std::string& text, const std::string& name,
                               TrajectoryFormat format, TrajectoryReadStats* stats_out = nullptr) {
  TrajectoryReadStats stats;
  auto t = parseTrajectory(text, name, TrajectoryReadOptions(), &stats);
  EXPECT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(stats.format, format) << name;
  if (stats_out != nullptr) *stats_out = stats;
  return t.ok() ? *t : core::Trajectory();
}

TrajectoryReadOptions withFormat(TrajectoryFormat f) {
  TrajectoryReadOptions o;
  o.format = f;
  return o;
}

// ---- exact seconds -------------------------------------------------------------------

TEST(ParseSecondsExactTest, DecimalAndExponentForms) {
  EXPECT_EQ(parseSecondsExact("1305031102.175304")->nanoseconds(), 1305031102175304000LL);
  EXPECT_EQ(parseSecondsExact("1.403715529112143517e+09")->nanoseconds(), 1403715529112143517LL);
  EXPECT_EQ(parseSecondsExact("1.13486e+09")->nanoseconds(), 1134860000000000000LL);
  EXPECT_EQ(parseSecondsExact("1.037359e-01")->nanoseconds(), 103735900LL);
  EXPECT_EQ(parseSecondsExact("0")->nanoseconds(), 0);
  EXPECT_EQ(parseSecondsExact("-0.5")->nanoseconds(), -500000000LL);
  EXPECT_EQ(parseSecondsExact("+2.")->nanoseconds(), 2000000000LL);
  EXPECT_EQ(parseSecondsExact(".25")->nanoseconds(), 250000000LL);
  EXPECT_EQ(parseSecondsExact("0.0000000014")->nanoseconds(), 1);  // rounds to nearest
  EXPECT_EQ(parseSecondsExact("0.0000000015")->nanoseconds(), 2);  // half away from zero
  EXPECT_EQ(parseSecondsExact("1e-12")->nanoseconds(), 0);
  // More digits than a double holds are still exact to the nanosecond.
  EXPECT_EQ(parseSecondsExact("1305031102.123456789")->nanoseconds(), 1305031102123456789LL);
}

TEST(ParseSecondsExactTest, RejectsNonNumbers) {
  for (const char* bad : {"", "nan", "inf", "-", "1.2.3", "1e", "1e+", "12abc", "0x10", " 1"}) {
    EXPECT_FALSE(parseSecondsExact(bad).ok()) << bad;
  }
  EXPECT_FALSE(parseSecondsExact("1e30").ok());  // beyond int64 nanoseconds
}

// ---- equal stamps ------------------------------------------------------------------

TEST(SpreadEqualStampsTest, SpreadsRunsOverTheFollowingGap) {
  const auto s = [](double sec) { return Timestamp::fromSeconds(sec); };
  std::vector<Timestamp> t = {s(10), s(10), s(10), s(10), s(20), s(20)};
  EXPECT_EQ(spreadEqualStamps(&t, 100000000), 4u);
  // The first run of 4 spreads over the 10 s gap; the last run has no following gap
  // and reuses the previous per-message step, 2.5 s.
  const std::vector<Timestamp> expected = {s(10), s(12.5), s(15), s(17.5), s(20), s(22.5)};
  EXPECT_EQ(t, expected);
}

TEST(SpreadEqualStampsTest, DistinctStampsAreUntouchedAndFallbackIsUsedAlone) {
  std::vector<Timestamp> t = {Timestamp(1), Timestamp(2), Timestamp(5)};
  EXPECT_EQ(spreadEqualStamps(&t, 7), 0u);
  EXPECT_EQ(t, (std::vector<Timestamp>{Timestamp(1), Timestamp(2), Timestamp(5)}));
  std::vector<Timestamp> same = {Timestamp(100), Timestamp(100), Timestamp(100)};
  EXPECT_EQ(spreadEqualStamps(&same, 7), 2u);
  EXPECT_EQ(same, (std::vector<Timestamp>{Timestamp(100), Timestamp(107), Timestamp(114)}));
}

// Found by fuzzing (tests/fuzz/regressions/carmen/stamp_step_overflow.clf): a run after a
// jump of 9e9 s reused a step so large that step * run length overflowed int64.
TEST(SpreadEqualStampsTest, HugeStepSaturatesInsteadOfOverflowing) {
  const std::int64_t big = 9'000'000'000'000'000'000;
  std::vector<Timestamp> t = {Timestamp(0), Timestamp(big), Timestamp(big), Timestamp(big)};
  EXPECT_EQ(spreadEqualStamps(&t, 100000000), 2u);
  EXPECT_EQ(t[1], Timestamp(big));
  // The run spreads over what is left up to the largest stamp, in order, never wrapping.
  EXPECT_GT(t[2], t[1]);
  EXPECT_GT(t[3], t[2]);
}

// ---- TUM ------------------------------------------------------------------------------

TEST(TumReaderTest, ReadsPosesCommentsAndCrLf) {
  const std::string text =
      "# ground truth trajectory\r\n"
      "# timestamp tx ty tz qx qy qz qw\r\n"
      "\r\n"
      "1305031102.175304 1.3405 0.6266 1.6575 0.6574 0.6126 -0.2949 -0.3248\r\n"
      "1305031102.185304\t1.5 0.5 0.25 0 0 0 1\r\n";
  const core::Trajectory t = parseDetected(text, "gt.txt", TrajectoryFormat::kTum);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamp(0).nanoseconds(), 1305031102175304000LL);
  EXPECT_DOUBLE_EQ(t.pose(0).translation().x(), 1.3405);
  // Quaternion in x y z w order, renormalised.
  const Eigen::Quaterniond q = t.pose(0).rotation();
  const double n = std::sqrt(0.6574 * 0.6574 + 0.6126 * 0.6126 + 0.2949 * 0.2949 + 0.3248 * 0.3248);
  EXPECT_NEAR(q.x(), 0.6574 / n, 1e-15);
  EXPECT_NEAR(q.w(), -0.3248 / n, 1e-15);
  EXPECT_TRUE(t.pose(1).rotation().isApprox(Eigen::Quaterniond::Identity()));
}

TEST(TumReaderTest, WrongColumnCountNamesFileAndLine) {
  const std::string text = "# c\n1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n";
  expectError(parseTrajectory(text, "est.txt"), {"est.txt:3:", "TUM expects 8", "found 7"});
  expectError(parseTrajectory("1 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1 9\n", "est.txt"),
              {"est.txt:2:", "found 9"});
}

TEST(TumReaderTest, NanAndBadQuaternionAreErrors) {
  expectError(parseTrajectory("1 0 nan 0 0 0 0 1\n", "a.txt"),
              {"a.txt:1:", "ty is 'nan'", "finite number"});
  expectError(parseTrajectory("1 0 0 0 0 0 0 1\nnan 0 0 0 0 0 0 1\n", "a.txt",
                              withFormat(TrajectoryFormat::kTum)),
              {"a.txt:2:", "t is 'nan'"});
  expectError(parseTrajectory("1 0 0 0 0 0 0 0\n", "a.txt"), {"a.txt:1:", "quaternion norm"});
  expectError(parseTrajectory("1 0 0 0 1 1 1 1\n", "a.txt"), {"quaternion norm is 2"});
  expectError(parseTrajectory("1 0 0 x 0 0 0 1\n", "a.txt"), {"tz is 'x'"});
}

TEST(TumReaderTest, UnsortedAndDuplicateFailByDefault) {
  const std::string unsorted = "1 0 0 0 0 0 0 1\n3 0 0 0 0 0 0 1\n2 0 0 0 0 0 0 1\n";
  expectError(parseTrajectory(unsorted, "u.txt"),
              {"u.txt:3:", "before the one on line 2", "order policy 'fail'"});
  const std::string dup = "1 0 0 0 0 0 0 1\n# x\n1 1 0 0 0 0 0 1\n";
  expectError(parseTrajectory(dup, "d.txt"), {"d.txt:3:", "duplicate of the one on line 1"});
}

TEST(TumReaderTest, SkipAndReorderPolicies) {
  const std::string text =
      "1 1 0 0 0 0 0 1\n3 3 0 0 0 0 0 1\n2 2 0 0 0 0 0 1\n3 30 0 0 0 0 0 1\n4 4 0 0 0 0 0 1\n";
  TrajectoryReadOptions o;
  o.order_policy = OrderPolicy::kSkip;
  TrajectoryReadStats stats;
  auto skipped = parseTrajectory(text, "s.txt", o, &stats);
  ASSERT_TRUE(skipped.ok()) << skipped.error();
  ASSERT_EQ(skipped->size(), 3u);  // 1, 3, 4
  EXPECT_EQ(stats.dropped_unsorted, 1u);
  EXPECT_EQ(stats.dropped_duplicates, 1u);
  EXPECT_DOUBLE_EQ(skipped->pose(1).translation().x(), 3.0);

  o.order_policy = OrderPolicy::kReorder;
  auto reordered = parseTrajectory(text, "s.txt", o, &stats);
  ASSERT_TRUE(reordered.ok()) << reordered.error();
  ASSERT_EQ(reordered->size(), 4u);  // 1, 2, 3 (the first one in the file), 4
  EXPECT_DOUBLE_EQ(reordered->pose(1).translation().x(), 2.0);
  EXPECT_DOUBLE_EQ(reordered->pose(2).translation().x(), 3.0);
  EXPECT_EQ(stats.dropped_duplicates, 1u);
  EXPECT_EQ(stats.dropped_unsorted, 0u);
  EXPECT_GT(stats.reordered, 0u);
}

TEST(TumReaderTest, MissingFileAndEmptyFile) {
  const auto dir = scratchDir("traj_missing");
  expectError(readTrajectory(dir / "nope.txt"), {"nope.txt", "no such file"});
  expectError(readTrajectory(dir), {"directory"});
  writeText(dir / "empty.txt", "# only a comment\n\n");
  expectError(readTrajectory(dir / "empty.txt"), {"empty.txt", "no records"});
  writeText(dir / "empty2.txt", "# only a comment\n");
  expectError(readTrajectory(dir / "empty2.txt", withFormat(TrajectoryFormat::kTum)),
              {"no tum pose records"});
}

TEST(TumWriterTest, RoundTripIsExact) {
  Trajectory t;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Quaterniond q(
        Eigen::AngleAxisd(0.3 * i + 0.1, Eigen::Vector3d(1, 2, 3).normalized()));
    ASSERT_TRUE(t.append(Timestamp(1305031102175304001LL + 33333333LL * i),
                         core::Pose3(q, Eigen::Vector3d(0.1 * i, -1.0 / 3.0, 1e-7 * i)))
                    .ok());
  }
  const auto dir = scratchDir("traj_tum_rt");
  ASSERT_TRUE(writeTum(dir / "t.txt", t).ok());
  auto back = readTrajectory(dir / "t.txt");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back->stamp(i), t.stamp(i));
    EXPECT_TRUE(back->pose(i).isApprox(t.pose(i), 1e-15));
  }
  // The write is atomic: no temporary is left behind.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

// ---- KITTI ----------------------------------------------------------------------------

TEST(KittiReaderTest, IndexStampsWithoutTimesFile) {
  const std::string text =
      "1 0 0 0 0 1 0 0 0 0 1 0\n"
      "0 -1 0 1.5 1 0 0 2.5 0 0 1 -3\n";
  const core::Trajectory t = parseDetected(text, "poses.txt", TrajectoryFormat::kKitti);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamp(0), Timestamp(0));
  EXPECT_EQ(t.stamp(1), Timestamp(1000000000));
  EXPECT_TRUE(t.pose(1).translation().isApprox(Eigen::Vector3d(1.5, 2.5, -3)));
  Eigen::Matrix3d r;
  r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  EXPECT_TRUE(t.pose(1).rotationMatrix().isApprox(r, 1e-15));
  TrajectoryReadOptions o;
  o.kitti_index_period_s = 0.1;
  auto tenth = parseTrajectory(text, "poses.txt", o);
  ASSERT_TRUE(tenth.ok());
  EXPECT_EQ(tenth->stamp(1), Timestamp(100000000));
}

TEST(KittiReaderTest, TimesFileAndItsErrors) {
  const auto dir = scratchDir("traj_kitti_times");
  const std::string poses = "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 1 0 1 0 0 0 0 1 0\n";
  writeText(dir / "times.txt", "0.000000e+00\n1.037359e-01\n");
  TrajectoryReadOptions o;
  o.kitti_times = dir / "times.txt";
  auto t = parseTrajectory(poses, "poses.txt", o);
  ASSERT_TRUE(t.ok()) << t.error();
  EXPECT_EQ(t->stamp(1).nanoseconds(), 103735900);
  writeText(dir / "short.txt", "0\n");
  o.kitti_times = dir / "short.txt";
  expectError(parseTrajectory(poses, "poses.txt", o), {"short.txt", "1 times", "2 poses"});
  writeText(dir / "bad.txt", "0\n0.1 0.2\n");
  o.kitti_times = dir / "bad.txt";
  expectError(parseTrajectory(poses, "poses.txt", o), {"bad.txt:2:", "one time"});
  o.kitti_times = dir / "missing.txt";
  expectError(parseTrajectory(poses, "poses.txt", o), {"missing.txt", "no such file"});
}

TEST(KittiReaderTest, MalformedLines) {
  expectError(
      parseTrajectory("1 0 0 0 0 1 0 0 0 0 1\n", "k.txt", withFormat(TrajectoryFormat::kKitti)),
      {"k.txt:1:", "KITTI expects 12", "found 11"});
  expectError(parseTrajectory("1 0 0 0 0 1 0 0 0 0 1 0\n2 0 0 0 0 2 0 0 0 0 2 0\n", "k.txt"),
              {"k.txt:2:", "not a rotation"});
  // A reflection is not a rotation either.
  expectError(parseTrajectory("1 0 0 0 0 1 0 0 0 0 -1 0\n", "k.txt"), {"not a rotation"});
  expectError(parseTrajectory("1 0 0 0 0 1 0 inf 0 0 1 0\n", "k.txt"),
              {"k.txt:1:", "field 8 is 'inf'"});
}

TEST(KittiWriterTest, RoundTripWithTimes) {
  Trajectory t;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.2 * i, Eigen::Vector3d::UnitY()));
    ASSERT_TRUE(
        t.append(Timestamp(103735900LL * i), core::Pose3(q, Eigen::Vector3d(i, 0.5 * i, 0.1)))
            .ok());
  }
  const auto dir = scratchDir("traj_kitti_rt");
  ASSERT_TRUE(writeKitti(dir / "p.txt", t, dir / "times.txt").ok());
  TrajectoryReadOptions o;
  o.kitti_times = dir / "times.txt";
  auto back = readTrajectory(dir / "p.txt", o);
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back->stamp(i), t.stamp(i));
    EXPECT_TRUE(back->pose(i).isApprox(t.pose(i), 1e-14));
  }
}

// ---- EuRoC ----------------------------------------------------------------------------

TEST(EurocReaderTest, ReadsNanosecondStampsExactly) {
  const std::string text =
      "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
      "q_RS_z [], v_RS_R_x [m s^-1]\n"
      "1403715524907143168,0.515356,1.996773,0.971104,0.161996,0.789985,-0.205376,0.554528,"
      "-0.002276\n"
      "1403715524912143104, 0.5, 2.0, 1.0, 1, 0, 0, 0\n";
  const core::Trajectory t = parseDetected(text, "gt.csv", TrajectoryFormat::kEuroc);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamp(0).nanoseconds(), 1403715524907143168LL);
  EXPECT_EQ(t.stamp(1).nanoseconds(), 1403715524912143104LL);
  // q is w x y z in EuRoC.
  const Eigen::Quaterniond q = t.pose(0).rotation();
  EXPECT_NEAR(q.w() / q.x(), 0.161996 / 0.789985, 1e-12);
  EXPECT_DOUBLE_EQ(t.pose(0).translation().y(), 1.996773);
}

TEST(EurocReaderTest, MalformedLines) {
  expectError(parseTrajectory("1,2,3,4,1,0,0\n", "e.csv", withFormat(TrajectoryFormat::kEuroc)),
              {"e.csv:1:", "at least 8", "found 7"});
  expectError(parseTrajectory("#h,a\n1.5,0,0,0,1,0,0,0\n", "e.csv"),
              {"e.csv:2:", "integer nanoseconds"});
  expectError(parseTrajectory("#h,a\n1,0,0,NaN,1,0,0,0\n", "e.csv"), {"e.csv:2:", "p_z is 'NaN'"});
  expectError(parseTrajectory("#h,a\n2,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n", "e.csv"),
              {"e.csv:3:", "before the one on line 2"});
}

// ---- CARMEN ---------------------------------------------------------------------------

std::string flaser(double x, double y, double th, const std::string& stamp) {
  // 3 readings; x y theta, then odometry, ipc timestamp, host, logger timestamp.
  return "FLASER 3 1.0 2.0 3.0 " + std::to_string(x) + " " + std::to_string(y) + " " +
         std::to_string(th) + " 9 9 9 " + stamp + " host " + stamp + "\n";
}

TEST(CarmenReaderTest, ReadsFlaserPosesPlainAndGzip) {
  const std::string text =
      "# message formats defined: PARAM SYNC ODOM FLASER\n"
      "PARAM robot_frontlaser_offset 0.0 nohost 0\n"
      "ODOM 0 0 0 0 0 0 0.1 pippo 0.1\n" +
      flaser(1, 2, 0.5, "0.2") + "NEFF 15\n" + flaser(3, 4, -0.5, "0.4");
  const auto dir = scratchDir("traj_carmen");
  writeText(dir / "a.log", text);
  writeGzip(dir / "a.log.gz", text);
  omnimapper::testing::writeBzip2(dir / "a.clf.bz2", text);
  for (const char* name : {"a.log", "a.log.gz", "a.clf.bz2"}) {
    TrajectoryReadStats stats;
    auto t = readTrajectory(dir / name, TrajectoryReadOptions(), &stats);
    ASSERT_TRUE(t.ok()) << t.error();
    EXPECT_EQ(stats.format, TrajectoryFormat::kCarmen);
    ASSERT_EQ(t->size(), 2u) << name;
    EXPECT_EQ(stats.skipped_records, 3u);  // PARAM, ODOM, NEFF
    EXPECT_EQ(t->stamp(0), Timestamp(200000000));
    EXPECT_TRUE(t->pose(1).translation().isApprox(Eigen::Vector3d(3, 4, 0)));
    EXPECT_NEAR(core::logQuaternion(t->pose(1).rotation()).z(), -0.5, 1e-12);
  }
}

TEST(CarmenReaderTest, TruncatedGzipIsAnError) {
  std::string text;
  for (int i = 0; i < 2000; ++i) text += flaser(i, 0, 0, std::to_string(i) + ".5");
  const auto dir = scratchDir("traj_carmen_trunc");
  writeGzip(dir / "full.log.gz", text);
  std::ifstream in(dir / "full.log.gz", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  writeText(dir / "cut.log.gz", bytes.substr(0, bytes.size() / 2));
  expectError(readTrajectory(dir / "cut.log.gz"), {"cut.log.gz"});
}

TEST(CarmenReaderTest, EqualStampsAreSpreadByDefault) {
  // As in the MIT CSAIL log: "%g" stamps with 6 significant digits, so consecutive
  // messages share 1.13486e+09 (and the next distinct value is 10^4 s later).
  std::string text;
  for (int i = 0; i < 4; ++i) text += flaser(i, 0, 0, "1.13486e+09");
  for (int i = 4; i < 6; ++i) text += flaser(i, 0, 0, "1.13487e+09");
  TrajectoryReadStats stats;
  auto t = parseTrajectory(text, "csail.log", TrajectoryReadOptions(), &stats);
  ASSERT_TRUE(t.ok()) << t.error();
  ASSERT_EQ(t->size(), 6u);
  EXPECT_EQ(stats.spread_stamps, 4u);
  const std::int64_t s0 = 1134860000000000000LL, second = 1000000000LL;
  EXPECT_EQ(t->stamp(0).nanoseconds(), s0);
  EXPECT_EQ(t->stamp(1).nanoseconds(), s0 + 2500 * second);
  EXPECT_EQ(t->stamp(4).nanoseconds(), s0 + 10000 * second);
  EXPECT_EQ(t->stamp(5).nanoseconds(), s0 + 12500 * second);  // the previous step
  // kKeep leaves them equal, and the default order policy then fails on the duplicate.
  TrajectoryReadOptions keep;
  keep.carmen_stamps = CarmenStampPolicy::kKeep;
  expectError(parseTrajectory(text, "csail.log", keep), {"csail.log:2:", "duplicate"});
}

TEST(CarmenReaderTest, RobotLaserWhenNoFlaser) {
  // ROBOTLASER1 type start fov res maxrange acc mode n r.. m e.. lx ly lth rx ry rth tv rv
  // fsd ssd turn ipc host logger.
  const std::string line1 =
      "ROBOTLASER1 0 -1.57 3.14 0.0175 81.9 0.01 0 2 1.0 2.0 1 0.5 "
      "1.5 2.5 0.25 1.4 2.4 0.25 0 0 0.3 0.1 0 100.5 host 100.5\n";
  const std::string line2 =
      "ROBOTLASER1 0 -1.57 3.14 0.0175 81.9 0.01 0 2 1.0 2.0 0 "
      "1.6 2.5 0.25 1.4 2.4 0.25 0 0 0.3 0.1 0 100.7 host 100.7\n";
  auto t = parseTrajectory(line1 + "ODOM 1 2 3 0 0 0 1 h 1\n" + line2, "r.log");
  ASSERT_TRUE(t.ok()) << t.error();
  ASSERT_EQ(t->size(), 2u);
  EXPECT_TRUE(t->pose(0).translation().isApprox(Eigen::Vector3d(1.5, 2.5, 0)));
  EXPECT_TRUE(t->pose(1).translation().isApprox(Eigen::Vector3d(1.6, 2.5, 0)));
  EXPECT_EQ(t->stamp(1), Timestamp(100700000000LL));
  expectError(parseTrajectory("ROBOTLASER1 0 -1.57 3.14 0.0175 81.9 0.01 0 2 1.0 2.0 0 1 2\n",
                              "r.log", withFormat(TrajectoryFormat::kCarmen)),
              {"r.log:1:", "2 readings and 0 remissions expects 26 fields, found 14"});
}

TEST(CarmenReaderTest, MalformedAndUnsorted) {
  expectError(parseTrajectory("FLASER 3 1 2 3 0 0 0 0 0 0 0.5 host\n", "m.log"),
              {"m.log:1:", "FLASER with 3 readings expects 14 fields", "found 13"});
  expectError(parseTrajectory("FLASER x 1\n", "m.log"), {"m.log:1:", "number of readings"});
  expectError(parseTrajectory("FLASER 0 nan 0 0 0 0 0 0.5 host 0.5\n", "m.log"),
              {"m.log:1:", "x is 'nan'"});
  expectError(parseTrajectory(flaser(0, 0, 0, "2.0") + flaser(1, 0, 0, "1.0"), "m.log"),
              {"m.log:2:", "before the one on line 1"});
  expectError(parseTrajectory("ODOM 0 0 0 0 0 0 1 h 1\n", "m.log"), {"no carmen pose records"});
  TrajectoryReadOptions o;
  o.order_policy = OrderPolicy::kReorder;
  auto t = parseTrajectory(flaser(0, 0, 0, "2.0") + flaser(1, 0, 0, "1.0"), "m.log", o);
  ASSERT_TRUE(t.ok());
  EXPECT_DOUBLE_EQ(t->pose(0).translation().x(), 1.0);
}

// ---- g2o ------------------------------------------------------------------------------

TEST(G2oReaderTest, VerticesAreTheTrajectory) {
  const std::string se2 =
      "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 1.5707963267948966\n"
      "EDGE_SE2 0 1 1 0 1.57 1 0 0 1 0 1\nFIX 0\n";
  TrajectoryReadStats stats;
  const core::Trajectory t = parseDetected(se2, "g.g2o", TrajectoryFormat::kG2o, &stats);
  EXPECT_EQ(stats.skipped_records, 2u);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamp(1), Timestamp(1000000000));
  EXPECT_NEAR(t.pose(1).rotationMatrix()(1, 0), 1.0, 1e-15);

  const std::string se3 =
      "VERTEX_SE3:QUAT 3 1 2 3 0 0 0 1\nVERTEX_SE3:QUAT 7 1 2 3 0 0 0.70710678118654752 "
      "0.70710678118654752\n";
  auto t3 = parseTrajectory(se3, "g.g2o");
  ASSERT_TRUE(t3.ok()) << t3.error();
  ASSERT_EQ(t3->size(), 2u);
  EXPECT_EQ(t3->stamp(0), Timestamp(3000000000LL));
  EXPECT_EQ(t3->stamp(1), Timestamp(7000000000LL));
}

TEST(G2oReaderTest, MalformedLines) {
  expectError(parseTrajectory("EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "e.g2o"), {"e.g2o", "no VERTEX"});
  expectError(parseTrajectory("VERTEX_SE2 0 0 0\n", "v.g2o"),
              {"v.g2o:1:", "VERTEX_SE2 expects 4 numbers", "found 3"});
  expectError(parseTrajectory("VERTEX_SE2 -1 0 0 0\n", "v.g2o"), {"v.g2o:1:", "vertex id"});
  expectError(parseTrajectory("VERTEX_SE2 2 0 0 0\nVERTEX_SE2 1 0 0 0\n", "v.g2o"),
              {"v.g2o:2:", "before"});
  expectError(parseTrajectory("VERTEX_SE2 0 0 0 0\nBOGUS 1\n", "v.g2o"), {"v.g2o:2:", "BOGUS"});
}

// ---- detection and names ------------------------------------------------------------

TEST(DetectFormatTest, FromTheFirstRecord) {
  EXPECT_EQ(*detectTrajectoryFormat("# c\n1 0 0 0 0 0 0 1\n", "x"), TrajectoryFormat::kTum);
  EXPECT_EQ(*detectTrajectoryFormat("1 0 0 0 0 1 0 0 0 0 1 0\n", "x"), TrajectoryFormat::kKitti);
  EXPECT_EQ(*detectTrajectoryFormat("#t,x\n1,0,0,0,1,0,0,0\n", "x"), TrajectoryFormat::kEuroc);
  EXPECT_EQ(*detectTrajectoryFormat("PARAM a b\n", "x"), TrajectoryFormat::kCarmen);
  EXPECT_EQ(*detectTrajectoryFormat("VERTEX_SE2 0 0 0 0\n", "x"), TrajectoryFormat::kG2o);
  // KAIST global_pose.csv: 13 values, integer stamp, a rotation in the [R|t] slots.
  EXPECT_EQ(*detectTrajectoryFormat("1544582648735466220,1,0,0,332997.6,0,1,0,4140823.1,0,0,1,"
                                    "19.5\n",
                                    "global_pose.csv"),
            TrajectoryFormat::kKaist);
  // 13 values whose 3x3 block is not a rotation stay EuRoC (a CSV with more columns).
  EXPECT_EQ(*detectTrajectoryFormat("1,2,3,4,5,6,7,8,9,10,11,12,13\n", "x"),
            TrajectoryFormat::kEuroc);
  expectError(detectTrajectoryFormat("\n1 2 3\n", "x.txt"), {"x.txt:2:", "3 fields"});
  expectError(detectTrajectoryFormat("HELLO 1\n", "x.txt"), {"x.txt:1:", "HELLO"});
  expectError(detectTrajectoryFormat("# nothing\n", "x.txt"), {"no records"});
}

TEST(DetectFormatTest, NamesRoundTrip) {
  for (auto f : {TrajectoryFormat::kAuto, TrajectoryFormat::kTum, TrajectoryFormat::kKitti,
                 TrajectoryFormat::kEuroc, TrajectoryFormat::kCarmen, TrajectoryFormat::kG2o,
                 TrajectoryFormat::kKaist}) {
    EXPECT_EQ(*parseTrajectoryFormat(trajectoryFormatName(f)), f);
  }
  expectError(parseTrajectoryFormat("csv"), {"csv", "known: auto, tum"});
  for (auto p : {OrderPolicy::kFail, OrderPolicy::kSkip, OrderPolicy::kReorder}) {
    EXPECT_EQ(*parseOrderPolicy(orderPolicyName(p)), p);
  }
  expectError(parseOrderPolicy("sort"), {"sort", "fail, skip, reorder"});
  TrajectoryReadOptions o;
  o.kitti_index_period_s = 0.0;
  EXPECT_FALSE(o.validate().empty());
  expectError(parseTrajectory("1 0 0 0 0 0 0 1\n", "x", o), {"kitti_index_period_s"});
}

}  // namespace
}  // namespace omnimapper::io
