// Tests of omnimapper/eval/evaluation.h end to end on synthetic trajectories:
// ATE exactly 0 for identical trajectories (every alignment mode), exactly the
// known offset without alignment and 0 after SE(3) alignment, Sim(3) recovers a
// known scale, association with a time offset, and the JSON layout.
#include "omnimapper/eval/evaluation.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "synthetic.h"

namespace omnimapper::eval {
namespace {

EvaluationOptions withAlignment(AlignmentMode m) {
  EvaluationOptions o;
  o.alignment = m;
  return o;
}

TEST(EvaluationTest, IdenticalTrajectoriesGiveExactlyZero) {
  const core::Trajectory gt = testing::integerPath(80);
  for (AlignmentMode m :
       {AlignmentMode::kNone, AlignmentMode::kSE3, AlignmentMode::kSim3, AlignmentMode::kOrigin}) {
    auto r = evaluate(gt, gt, withAlignment(m));
    ASSERT_TRUE(r.ok()) << r.error();
    EXPECT_EQ(r->matched.size(), 80u);
    EXPECT_EQ(r->ape.translation.rmse, 0.0) << alignmentModeName(m);
    EXPECT_EQ(r->ape.translation.max, 0.0) << alignmentModeName(m);
    EXPECT_EQ(r->ape.rotation_deg.max, 0.0) << alignmentModeName(m);
    EXPECT_EQ(r->rpe.translation.max, 0.0) << alignmentModeName(m);
  }
}

TEST(EvaluationTest, ConstantOffsetExactWithoutAlignmentZeroAfterSe3) {
  const core::Trajectory gt = testing::integerPath(80);
  const core::Trajectory est = testing::translated(gt, Eigen::Vector3d(0.5, 1.0, 1.0));
  auto none = evaluate(gt, est, withAlignment(AlignmentMode::kNone));
  ASSERT_TRUE(none.ok()) << none.error();
  EXPECT_EQ(none->ape.translation.rmse, 1.5);
  EXPECT_EQ(none->ape.translation.min, 1.5);
  EXPECT_EQ(none->ape.translation.max, 1.5);
  auto se3 = evaluate(gt, est, withAlignment(AlignmentMode::kSE3));
  ASSERT_TRUE(se3.ok()) << se3.error();
  EXPECT_LT(se3->ape.translation.max, 1e-12);
  EXPECT_LT(se3->ape.rotation_deg.max, 1e-9);
  EXPECT_TRUE(se3->alignment.translation.isApprox(-Eigen::Vector3d(0.5, 1.0, 1.0), 1e-12));
  auto origin = evaluate(gt, est, withAlignment(AlignmentMode::kOrigin));
  ASSERT_TRUE(origin.ok());
  EXPECT_LT(origin->ape.translation.max, 1e-12);
}

TEST(EvaluationTest, Sim3RecoversAKnownScale) {
  // est = (1 / 3) * R * gt + t: a monocular estimate at a third of the true scale.
  const core::Trajectory gt = testing::integerPath(60);
  const core::Pose3 T(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.8, Eigen::Vector3d(1, 1, 0).normalized())),
      Eigen::Vector3d(2, -3, 4));
  core::Trajectory est;
  for (const core::StampedPose3& p : gt) {
    ASSERT_TRUE(est.append(p.stamp, core::Pose3(T.rotation() * p.pose.rotation(),
                                                T * (p.pose.translation() / 3.0)))
                    .ok());
  }
  auto sim3 = evaluate(gt, est, withAlignment(AlignmentMode::kSim3));
  ASSERT_TRUE(sim3.ok()) << sim3.error();
  EXPECT_NEAR(sim3->alignment.scale, 3.0, 1e-12);
  EXPECT_LT(sim3->ape.translation.max, 1e-11);
  EXPECT_LT(sim3->ape.rotation_deg.max, 1e-9);
  EXPECT_LT(sim3->rpe.translation.max, 1e-11);  // the RPE is scale-corrected too
  auto se3 = evaluate(gt, est, withAlignment(AlignmentMode::kSE3));
  ASSERT_TRUE(se3.ok());
  EXPECT_GT(se3->ape.translation.rmse, 0.5);
  EXPECT_EQ(se3->alignment.scale, 1.0);
}

TEST(EvaluationTest, AssociationWithTimeOffset) {
  const core::Trajectory gt = testing::integerPath(30);  // 10 Hz from 1000 s
  core::Trajectory est;
  // Every other pose, stamped 3 ms late, and then shifted by 50 s.
  for (std::size_t i = 0; i < gt.size(); i += 2) {
    ASSERT_TRUE(
        est.append(core::Timestamp(gt.stamp(i).nanoseconds() + 3000000 - 50000000000LL), gt.pose(i))
            .ok());
  }
  auto r = evaluate(gt, est);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("no estimated pose"), std::string::npos) << r.error();
  EvaluationOptions o;
  o.association.offset_s = 50.0;
  o.alignment = AlignmentMode::kNone;
  auto shifted = evaluate(gt, est, o);
  ASSERT_TRUE(shifted.ok()) << shifted.error();
  EXPECT_EQ(shifted->matched.size(), 15u);
  EXPECT_EQ(shifted->ape.translation.max, 0.0);
  o.association.max_diff_s = 0.002;
  EXPECT_FALSE(evaluate(gt, est, o).ok());
}

TEST(EvaluationTest, JsonHasTheDocumentedKeys) {
  const core::Trajectory gt = testing::integerPath(40);
  const core::Trajectory est = testing::translated(gt, Eigen::Vector3d(0.5, 1.0, 1.0));
  EvaluationOptions o;
  o.alignment = AlignmentMode::kNone;
  auto r = evaluate(gt, est, o);
  ASSERT_TRUE(r.ok());
  auto text = toJson(*r, o);
  ASSERT_TRUE(text.ok()) << text.error();
  EXPECT_EQ(text->find('\n'), std::string::npos);  // one line
  const nlohmann::ordered_json json = nlohmann::ordered_json::parse(*text);
  EXPECT_EQ(json.at("pairs"), 40);
  const auto& ape = json.at("ape");
  // The statistics in the documented order, then the pair count and rotation.
  std::vector<std::string> keys;
  for (const auto& [key, value] : ape.items()) keys.push_back(key);
  EXPECT_EQ(keys, (std::vector<std::string>{"rmse", "mean", "median", "std", "min", "max", "sse",
                                            "pairs", "rot_deg"}));
  EXPECT_EQ(ape.at("rmse"), 1.5);
  EXPECT_EQ(ape.at("mean"), 1.5);
  EXPECT_EQ(ape.at("std"), 0.0);
  EXPECT_TRUE(ape.at("rot_deg").contains("rmse"));
  EXPECT_EQ(json.at("rpe").at("pairs"), 39);
  EXPECT_TRUE(json.at("kitti_drift").contains("t_percent"));
  EXPECT_EQ(json.at("alignment").at("mode"), "none");
  EXPECT_EQ(json.at("alignment").at("rotation").size(), 3u);
  for (const char* key : {"gt_poses", "est_poses", "options"}) EXPECT_TRUE(json.contains(key)) << key;
  EXPECT_NE(formatReport(*r, o).find("APE"), std::string::npos);
  // Shorter than the shortest KITTI segment (100 m): no drift.
  const core::Trajectory short_gt = testing::integerPath(8);
  auto s = evaluate(short_gt, short_gt, o);
  ASSERT_TRUE(s.ok());
  auto short_text = toJson(*s, o);
  ASSERT_TRUE(short_text.ok()) << short_text.error();
  EXPECT_TRUE(nlohmann::ordered_json::parse(*short_text).at("kitti_drift").is_null());
}

TEST(EvaluationTest, InvalidOptionsAreErrors) {
  const core::Trajectory gt = testing::integerPath(10);
  EvaluationOptions o;
  o.rpe.delta = 0;
  auto r = evaluate(gt, gt, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("delta"), std::string::npos);
  o = EvaluationOptions();
  o.association.max_diff_s = -0.1;
  EXPECT_FALSE(evaluate(gt, gt, o).ok());
}

}  // namespace
}  // namespace omnimapper::eval
