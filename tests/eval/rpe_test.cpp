// Tests of omnimapper/eval/rpe.h: evo's pair selection (counts for frames,
// metres and seconds, consecutive and all pairs) and known relative errors.
#include "omnimapper/eval/rpe.h"

#include <gtest/gtest.h>

#include "synthetic.h"

namespace omnimapper::eval {
namespace {

MatchedPoses matchedAll(const core::Trajectory& gt, const core::Trajectory& est) {
  return matchPoses(gt, est, associate(gt, est));
}

RpeOptions opts(double delta, DeltaUnit unit, bool all = false) {
  RpeOptions o;
  o.delta = delta;
  o.unit = unit;
  o.all_pairs = all;
  return o;
}

TEST(RpePairsTest, Frames) {
  const MatchedPoses m = matchedAll(testing::straightLine(101), testing::straightLine(101));
  auto consecutive = selectRpePairs(m.est, m.stamps, opts(10, DeltaUnit::kFrames));
  ASSERT_TRUE(consecutive.ok());
  ASSERT_EQ(consecutive->size(), 10u);  // (0,10) ... (90,100)
  EXPECT_EQ((*consecutive)[9].first, 90u);
  EXPECT_EQ((*consecutive)[9].second, 100u);
  auto all = selectRpePairs(m.est, m.stamps, opts(10, DeltaUnit::kFrames, true));
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 91u);  // (i, i + 10) for i = 0..90
  auto one = selectRpePairs(m.est, m.stamps, RpeOptions());
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one->size(), 100u);  // evo's default, 1 frame
}

TEST(RpePairsTest, MetresLikeEvo) {
  // 1 m per pose, 100 m in total. evo marks the poses where 10 m have accumulated since
  // the last mark, starting at pose 0 but without marking it: 10, 20, ..., 100.
  const MatchedPoses m = matchedAll(testing::straightLine(101), testing::straightLine(101));
  auto consecutive = selectRpePairs(m.est, m.stamps, opts(10, DeltaUnit::kMeters));
  ASSERT_TRUE(consecutive.ok());
  ASSERT_EQ(consecutive->size(), 9u);
  EXPECT_EQ((*consecutive)[0].first, 10u);
  EXPECT_EQ((*consecutive)[0].second, 20u);
  // All pairs: i = 0..90 reach 10 m exactly; i = 91 reaches only 9 m at the end, which
  // is still within evo's default 10 % tolerance.
  auto all = selectRpePairs(m.est, m.stamps, opts(10, DeltaUnit::kMeters, true));
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 92u);
  EXPECT_EQ((*all)[5].second, 15u);
  EXPECT_EQ(all->back().first, 91u);
  EXPECT_EQ(all->back().second, 100u);
  RpeOptions strict = opts(10, DeltaUnit::kMeters, true);
  strict.rel_tolerance = 0.05;
  EXPECT_EQ(selectRpePairs(m.est, m.stamps, strict)->size(), 91u);
  // 0.75 m steps: with a 10 % tolerance 10 m is reached within +-1 m by 13 or 14 steps
  // (9.75 m or 10.5 m); the nearer one wins.
  const MatchedPoses s =
      matchedAll(testing::straightLine(41, 0.75), testing::straightLine(41, 0.75));
  auto near = selectRpePairs(s.est, s.stamps, opts(10, DeltaUnit::kMeters, true));
  ASSERT_TRUE(near.ok());
  EXPECT_EQ((*near)[0].second, 13u);
}

TEST(RpePairsTest, Seconds) {
  // 10 Hz, 10 s. Consecutive marks every 1 s of elapsed time: 1, 2, ..., 10 s.
  const MatchedPoses m = matchedAll(testing::straightLine(101), testing::straightLine(101));
  auto consecutive = selectRpePairs(m.est, m.stamps, opts(1.0, DeltaUnit::kSeconds));
  ASSERT_TRUE(consecutive.ok());
  EXPECT_EQ(consecutive->size(), 9u);
  auto all = selectRpePairs(m.est, m.stamps, opts(1.0, DeltaUnit::kSeconds, true));
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->size(), 91u);
  EXPECT_EQ((*all)[0].second, 10u);
}

TEST(RpePairsTest, NoPairsAndBadOptionsAreErrors) {
  const MatchedPoses m = matchedAll(testing::straightLine(5), testing::straightLine(5));
  auto none = selectRpePairs(m.est, m.stamps, opts(100, DeltaUnit::kMeters));
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().find("smaller delta"), std::string::npos) << none.error();
  EXPECT_FALSE(selectRpePairs(m.est, m.stamps, opts(1.5, DeltaUnit::kFrames)).ok());
  EXPECT_FALSE(selectRpePairs(m.est, m.stamps, opts(0, DeltaUnit::kMeters)).ok());
  EXPECT_FALSE(selectRpePairs(m.est, m.stamps, opts(-1, DeltaUnit::kSeconds)).ok());
  EXPECT_EQ(*parseDeltaUnit("m"), DeltaUnit::kMeters);
  EXPECT_EQ(*parseDeltaUnit("frames"), DeltaUnit::kFrames);
  EXPECT_EQ(*parseDeltaUnit("s"), DeltaUnit::kSeconds);
  EXPECT_FALSE(parseDeltaUnit("deg").ok());
}

TEST(RpeTest, IdenticalIsZeroAndOffsetDoesNotMatter) {
  const core::Trajectory gt = testing::integerPath(60);
  auto same = computeRpe(matchedAll(gt, gt), opts(5, DeltaUnit::kFrames));
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(same->translation.max, 0.0);
  EXPECT_EQ(same->rotation_deg.max, 0.0);
  // A constant world offset leaves every relative motion unchanged.
  auto moved = computeRpe(matchedAll(gt, testing::translated(gt, Eigen::Vector3d(0.5, 1, 1))),
                          opts(5, DeltaUnit::kFrames));
  ASSERT_TRUE(moved.ok());
  EXPECT_LT(moved->translation.max, 1e-12);
}

TEST(RpeTest, KnownScaleError) {
  // The estimate moves 2 m per pose where the truth moves 1 m: over 10 frames the
  // relative translation is off by exactly 10 m.
  auto r = computeRpe(matchedAll(testing::straightLine(51), testing::straightLine(51, 2.0)),
                      opts(10, DeltaUnit::kFrames));
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->pairs.size(), 5u);
  EXPECT_EQ(r->translation.rmse, 10.0);
  EXPECT_EQ(r->translation.min, 10.0);
  EXPECT_EQ(r->rotation_deg.max, 0.0);
  EXPECT_EQ(r->stamps[0], core::Timestamp(1000000000));
  // Pairs chosen on the reference: 10 m on the truth is 10 frames, on the estimate 5.
  RpeOptions o = opts(10, DeltaUnit::kMeters);
  auto est_pairs =
      computeRpe(matchedAll(testing::straightLine(51), testing::straightLine(51, 2.0)), o);
  o.pairs_from_reference = true;
  auto ref_pairs =
      computeRpe(matchedAll(testing::straightLine(51), testing::straightLine(51, 2.0)), o);
  ASSERT_TRUE(est_pairs.ok() && ref_pairs.ok());
  EXPECT_EQ(est_pairs->pairs[0].second - est_pairs->pairs[0].first, 5u);
  EXPECT_EQ(ref_pairs->pairs[0].second - ref_pairs->pairs[0].first, 10u);
}

TEST(RpeTest, KnownRotationError) {
  // The estimate turns 1 degree more about z over each pair of 1 frame.
  core::Trajectory gt = testing::straightLine(11), est;
  for (std::size_t i = 0; i < gt.size(); ++i) {
    const double a = static_cast<double>(i) * M_PI / 180.0;
    ASSERT_TRUE(est.append(gt.stamp(i), core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(
                                                        a, Eigen::Vector3d::UnitZ())),
                                                    gt.pose(i).translation()))
                    .ok());
  }
  auto r = computeRpe(matchedAll(gt, est), opts(1, DeltaUnit::kFrames));
  ASSERT_TRUE(r.ok());
  EXPECT_NEAR(r->rotation_deg.mean, 1.0, 1e-9);
  EXPECT_NEAR(r->rotation_deg.std, 0.0, 1e-9);
}

}  // namespace
}  // namespace omnimapper::eval
