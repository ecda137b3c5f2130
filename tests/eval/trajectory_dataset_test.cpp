// Dataset test: every trajectory file in ../shared/data/trajectories and the two
// CARMEN logs in laser2d/radish_corrected load with the documented policies, and
// evaluations on them give plausible numbers.
#include <gtest/gtest.h>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"
#include "test_data.h"

namespace omnimapper::io {
namespace {

using core::Timestamp;
using omnimapper::testing::dataPath;

core::Trajectory load(const std::string& relative, TrajectoryReadOptions o = {},
                      TrajectoryReadStats* stats = nullptr) {
  auto t = readTrajectory(dataPath(relative), o, stats);
  EXPECT_TRUE(t.ok()) << t.error();
  return t.ok() ? *t : core::Trajectory();
}

TEST(TrajectoryDatasetTest, TumFiles) {
  TrajectoryReadStats stats;
  const core::Trajectory gt = load("trajectories/freiburg1_xyz-groundtruth.txt", {}, &stats);
  EXPECT_EQ(stats.format, TrajectoryFormat::kTum);
  EXPECT_EQ(gt.size(), 3000u);
  EXPECT_EQ(load("trajectories/freiburg1_xyz-rgbdslam.txt").size(), 788u);
  EXPECT_EQ(load("trajectories/freiburg1_xyz-rgbdslam_drift.txt").size(), 788u);
  const core::Trajectory orb = load("trajectories/freiburg1_xyz-ORB_kf_mono.txt");
  ASSERT_EQ(orb.size(), 32u);
  EXPECT_EQ(orb.stamp(0).nanoseconds(), 1305031110043299000LL);
}

TEST(TrajectoryDatasetTest, EurocGroundTruthAndEstimateWithDuplicates) {
  TrajectoryReadStats stats;
  const core::Trajectory gt = load("trajectories/V102_groundtruth.csv", {}, &stats);
  EXPECT_EQ(stats.format, TrajectoryFormat::kEuroc);
  ASSERT_EQ(gt.size(), 16702u);
  EXPECT_EQ(gt.stamp(0).nanoseconds(), 1403715524907143168LL);
  // V102.txt repeats four stamps (with different poses): the default policy names the
  // first; skipping keeps the first pose of each stamp.
  auto strict = readTrajectory(dataPath("trajectories/V102.txt"));
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().find("V102.txt:433:"), std::string::npos) << strict.error();
  TrajectoryReadOptions skip;
  skip.order_policy = OrderPolicy::kSkip;
  const core::Trajectory est = load("trajectories/V102.txt", skip, &stats);
  EXPECT_EQ(est.size(), 803u);
  EXPECT_EQ(stats.dropped_duplicates, 4u);
  EXPECT_EQ(est.stamp(0).nanoseconds(), 1403715529112143517LL);  // exact, 19 digits
}

TEST(TrajectoryDatasetTest, KittiWithAndWithoutTimes) {
  TrajectoryReadOptions o;
  o.kitti_times = dataPath("trajectories/KITTI_00_gt_times.txt");
  const core::Trajectory timed = load("trajectories/KITTI_00_gt.txt", o);
  ASSERT_EQ(timed.size(), 4541u);
  EXPECT_EQ(timed.stamp(1).nanoseconds(), 103735900LL);
  EXPECT_EQ(timed.endTime().nanoseconds(), 470581600000LL);
  const core::Trajectory indexed = load("trajectories/KITTI_00_ORB.txt");
  ASSERT_EQ(indexed.size(), 4541u);
  EXPECT_EQ(indexed.endTime(), Timestamp::fromSeconds(4540));
  EXPECT_GT(timed.length(), 3700.0);  // sequence 00 is about 3.7 km
  EXPECT_LT(timed.length(), 3800.0);
}

TEST(TrajectoryDatasetTest, CarmenIntelHasUnsortedScans) {
  const std::string intel = "laser2d/radish_corrected/intel-corrected.log.gz";
  auto strict = readTrajectory(dataPath(intel));
  ASSERT_FALSE(strict.ok());
  EXPECT_NE(strict.error().find("intel-corrected.log.gz:5647:"), std::string::npos)
      << strict.error();
  TrajectoryReadOptions o;
  o.order_policy = OrderPolicy::kReorder;
  TrajectoryReadStats stats;
  const core::Trajectory t = load(intel, o, &stats);
  EXPECT_EQ(stats.format, TrajectoryFormat::kCarmen);
  EXPECT_EQ(t.size(), 910u);
  EXPECT_EQ(stats.spread_stamps, 0u);
  EXPECT_EQ(stats.reordered, 8u);                        // four swapped neighbours
  EXPECT_EQ(stats.skipped_records, 14541u + 910u + 2u);  // ODOM, NEFF, PARAM
  o.order_policy = OrderPolicy::kSkip;
  EXPECT_EQ(load(intel, o).size(), 906u);
}

TEST(TrajectoryDatasetTest, CarmenCsailEqualStampsAreSpread) {
  TrajectoryReadStats stats;
  const core::Trajectory t = load("laser2d/radish_corrected/csail-corrected.log.gz", {}, &stats);
  ASSERT_EQ(t.size(), 406u);
  // 365 scans print as 1.13486e+09 and 41 as 1.13487e+09: 364 + 40 are moved.
  EXPECT_EQ(stats.spread_stamps, 404u);
  const std::int64_t s0 = 1134860000LL * 1000000000LL, gap = 10000LL * 1000000000LL;
  EXPECT_EQ(t.stamp(0).nanoseconds(), s0);
  EXPECT_EQ(t.stamp(365).nanoseconds(), s0 + gap);
  EXPECT_EQ(t.stamp(1).nanoseconds(), s0 + gap / 365);
  EXPECT_EQ(t.stamp(405).nanoseconds(), s0 + gap + 40 * (gap / 365));
  // Evaluated against itself it is exactly consistent.
  auto r = eval::evaluate(t, t);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->matched.size(), 406u);
  EXPECT_EQ(r->ape.translation.max, 0.0);
}

TEST(TrajectoryDatasetTest, G2oVertices) {
  EXPECT_EQ(load("posegraph/intel.g2o").size(), 1728u);
  EXPECT_EQ(load("posegraph/sphere2500.g2o").size(), 2500u);
  auto edges_only = readTrajectory(dataPath("posegraph/CSAIL.g2o"));
  ASSERT_FALSE(edges_only.ok());
  EXPECT_NE(edges_only.error().find("no VERTEX"), std::string::npos);
}

TEST(TrajectoryDatasetTest, TumEvaluationsArePlausible) {
  const core::Trajectory gt = load("trajectories/freiburg1_xyz-groundtruth.txt");
  const core::Trajectory est = load("trajectories/freiburg1_xyz-rgbdslam.txt");
  const core::Trajectory drift = load("trajectories/freiburg1_xyz-rgbdslam_drift.txt");
  auto r = eval::evaluate(gt, est);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ(r->matched.size(), 785u);         // 3 estimates have no ground truth within 10 ms
  EXPECT_GT(r->ape.translation.rmse, 0.005);  // RGBDSLAM on fr1/xyz: about 1.3 cm
  EXPECT_LT(r->ape.translation.rmse, 0.03);
  auto d = eval::evaluate(gt, drift);
  ASSERT_TRUE(d.ok()) << d.error();
  EXPECT_GT(d->ape.translation.rmse, r->ape.translation.rmse);
  // The monocular keyframes need Sim(3): SE(3) leaves a scale error.
  const core::Trajectory mono = load("trajectories/freiburg1_xyz-ORB_kf_mono.txt");
  eval::EvaluationOptions o;
  o.alignment = eval::AlignmentMode::kSim3;
  auto sim3 = eval::evaluate(gt, mono, o);
  ASSERT_TRUE(sim3.ok()) << sim3.error();
  EXPECT_EQ(sim3->matched.size(), 32u);
  EXPECT_LT(sim3->ape.translation.rmse, 0.03);
  EXPECT_GT(sim3->alignment.scale, 1.0);
  o.alignment = eval::AlignmentMode::kSE3;
  auto se3 = eval::evaluate(gt, mono, o);
  ASSERT_TRUE(se3.ok());
  EXPECT_GT(se3->ape.translation.rmse, sim3->ape.translation.rmse);
}

TEST(TrajectoryDatasetTest, EurocEvaluationIsPlausible) {
  const core::Trajectory gt = load("trajectories/V102_groundtruth.csv");
  TrajectoryReadOptions skip;
  skip.order_policy = OrderPolicy::kSkip;
  const core::Trajectory est = load("trajectories/V102.txt", skip);
  eval::EvaluationOptions o;
  o.rpe.delta = 1.0;
  o.rpe.unit = eval::DeltaUnit::kSeconds;
  auto r = eval::evaluate(gt, est, o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_GT(r->matched.size(), 780u);
  EXPECT_LT(r->ape.translation.rmse, 0.2);
  EXPECT_GT(r->rpe.pairs.size(), 70u);  // about 80 s of estimate
}

}  // namespace
}  // namespace omnimapper::io
