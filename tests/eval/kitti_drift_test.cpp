// Tests of omnimapper/eval/kitti_drift.h: segment selection as the KITTI devkit
// (first frame past the length, every 10th start frame) and known drift values.
#include "omnimapper/eval/kitti_drift.h"

#include <gtest/gtest.h>

#include "synthetic.h"

namespace omnimapper::eval {
namespace {

MatchedPoses matchedAll(const core::Trajectory& gt, const core::Trajectory& est) {
  return matchPoses(gt, est, associate(gt, est));
}

TEST(KittiDriftTest, SegmentsAndZeroForIdentical) {
  const core::Trajectory gt = testing::straightLine(1000);  // 999 m, 1 m per frame
  const KittiDriftResult r = computeKittiDrift(matchedAll(gt, gt));
  // A segment of length L from frame f ends at f + L + 1 (dist must exceed L), which
  // must exist: f <= 998 - L, f a multiple of 10.
  std::size_t expected = 0;
  for (int len = 100; len <= 800; len += 100)
    expected += static_cast<std::size_t>((998 - len) / 10 + 1);
  EXPECT_EQ(r.segments.size(), expected);
  EXPECT_EQ(r.translation_percent, 0.0);
  EXPECT_EQ(r.rotation_deg_per_100m, 0.0);
  EXPECT_EQ(r.segments.front().first_frame, 0u);
  EXPECT_EQ(r.segments.front().length, 100.0);
}

TEST(KittiDriftTest, ScaleDriftInPercent) {
  // The estimate travels 1 % too far: a segment of L + 1 m of truth is off by
  // 0.01 (L + 1) m, a ratio of 0.01 (L + 1) / L.
  const core::Trajectory gt = testing::straightLine(1000);
  const core::Trajectory est = testing::straightLine(1000, 1.01);
  const KittiDriftResult r = computeKittiDrift(matchedAll(gt, est));
  double sum = 0.0;
  for (const KittiSegmentError& s : r.segments) sum += 0.01 * (s.length + 1.0) / s.length;
  const double expected = 100.0 * sum / static_cast<double>(r.segments.size());
  EXPECT_NEAR(r.translation_percent, expected, 1e-9);
  EXPECT_NEAR(r.translation_percent, 1.0, 0.01);
  EXPECT_EQ(r.rotation_deg_per_100m, 0.0);
}

TEST(KittiDriftTest, ShortPathHasNoSegments) {
  const core::Trajectory gt = testing::straightLine(50);
  EXPECT_TRUE(computeKittiDrift(matchedAll(gt, gt)).segments.empty());
  KittiDriftOptions o;
  o.lengths = {10.0};
  o.step_frames = 5;
  const KittiDriftResult r = computeKittiDrift(matchedAll(gt, gt), o);
  EXPECT_EQ(r.segments.size(), 8u);  // f = 0, 5, ..., 35 (f + 11 <= 49)
}

}  // namespace
}  // namespace omnimapper::eval
