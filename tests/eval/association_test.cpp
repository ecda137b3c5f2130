// Tests of omnimapper/eval/association.h: nearest stamp within max_diff, time
// offsets, one-to-one matching and the matched pose lists.
#include "omnimapper/eval/association.h"

#include <gtest/gtest.h>

namespace omnimapper::eval {
namespace {

using core::Timestamp;
using core::Trajectory;

Trajectory atSeconds(const std::vector<double>& stamps) {
  Trajectory t;
  for (std::size_t i = 0; i < stamps.size(); ++i) {
    EXPECT_TRUE(t.append(Timestamp::fromSeconds(stamps[i]),
                         core::Pose3(Eigen::Quaterniond::Identity(),
                                     Eigen::Vector3d(static_cast<double>(i), 0, 0)))
                    .ok());
  }
  return t;
}

TEST(AssociationTest, MatchesWithinMaxDiff) {
  const Trajectory gt = atSeconds({0.0, 0.1, 0.2, 0.3, 0.4});
  const Trajectory est = atSeconds({0.004, 0.109, 0.2115, 0.3, 0.55});
  const auto pairs = associate(gt, est);  // 0.01 s
  ASSERT_EQ(pairs.size(), 3u);
  EXPECT_EQ(pairs[0].gt, 0u);
  EXPECT_EQ(pairs[0].est, 0u);
  EXPECT_EQ(pairs[1].gt, 1u);
  EXPECT_EQ(pairs[2].gt, 3u);  // 0.2115 is 11.5 ms away from 0.2: rejected
  AssociationOptions wide;
  wide.max_diff_s = 0.02;
  EXPECT_EQ(associate(gt, est, wide).size(), 4u);
}

TEST(AssociationTest, OffsetShiftsTheEstimate) {
  const Trajectory gt = atSeconds({10.0, 11.0, 12.0});
  const Trajectory est = atSeconds({0.5, 1.5, 2.5});
  EXPECT_TRUE(associate(gt, est).empty());
  AssociationOptions o;
  o.offset_s = 9.5;
  const auto pairs = associate(gt, est, o);
  ASSERT_EQ(pairs.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(pairs[i].gt, i);
    EXPECT_EQ(pairs[i].est, i);
  }
}

TEST(AssociationTest, OneToOneTakesTheNearest) {
  // Both estimates are nearest to ground-truth stamp 1.0; only the nearer one (3 ms)
  // gets it. 0.995 has no other partner within 10 ms (1.012 is 17 ms away), and
  // 1.012's only candidate, 1.003, is taken: evo would pair 1.0 twice instead.
  const Trajectory gt = atSeconds({1.0, 1.012});
  const Trajectory est = atSeconds({0.995, 1.003});
  const auto pairs = associate(gt, est);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].gt, 0u);
  EXPECT_EQ(pairs[0].est, 1u);
}

TEST(AssociationTest, NoPoseIsUsedTwice) {
  const Trajectory gt = atSeconds({1.0, 1.002, 1.004});
  const Trajectory est = atSeconds({1.001});
  const auto pairs = associate(gt, est);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_EQ(pairs[0].est, 0u);
  EXPECT_EQ(pairs[0].gt, 0u);  // tie 1 ms / 1 ms: the lower gt index
}

TEST(AssociationTest, MatchPosesFollowsThePairs) {
  const Trajectory gt = atSeconds({0.0, 1.0, 2.0});
  const Trajectory est = atSeconds({1.0, 2.0});
  const auto pairs = associate(gt, est);
  const MatchedPoses m = matchPoses(gt, est, pairs);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m.stamps[0], Timestamp::fromSeconds(1.0));
  EXPECT_DOUBLE_EQ(m.gt[0].translation().x(), 1.0);
  EXPECT_DOUBLE_EQ(m.est[0].translation().x(), 0.0);
}

TEST(AssociationTest, Validate) {
  AssociationOptions o;
  EXPECT_TRUE(o.validate().empty());
  o.max_diff_s = -1;
  EXPECT_FALSE(o.validate().empty());
}

}  // namespace
}  // namespace omnimapper::eval
