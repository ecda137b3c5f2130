// Tests of omnimapper/eval/alignment.h: Umeyama recovers a known SE(3) and
// Sim(3) transform from noise-free points (both directions), handles planar
// points, rejects degenerate ones, and the origin alignment is exact.
#include "omnimapper/eval/alignment.h"

#include <gtest/gtest.h>

#include <random>

namespace omnimapper::eval {
namespace {

Eigen::Matrix3Xd randomPoints(int n, unsigned seed, bool planar = false) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-10.0, 10.0);
  Eigen::Matrix3Xd p(3, n);
  for (int i = 0; i < n; ++i) p.col(i) = Eigen::Vector3d(u(rng), u(rng), planar ? 0.0 : u(rng));
  return p;
}

Similarity3 knownTransform(double scale) {
  Similarity3 s;
  s.rotation = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  s.translation = Eigen::Vector3d(3.0, -1.5, 0.25);
  s.scale = scale;
  return s;
}

Eigen::Matrix3Xd applyAll(const Similarity3& s, const Eigen::Matrix3Xd& p) {
  Eigen::Matrix3Xd out(3, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) out.col(i) = s.apply(Eigen::Vector3d(p.col(i)));
  return out;
}

TEST(UmeyamaTest, RecoversSe3) {
  const Eigen::Matrix3Xd src = randomPoints(50, 1);
  const Similarity3 truth = knownTransform(1.0);
  auto fit = umeyamaAlignment(src, applyAll(truth, src), false);
  ASSERT_TRUE(fit.ok()) << fit.error();
  EXPECT_TRUE(fit->rotation.isApprox(truth.rotation, 1e-12));
  EXPECT_TRUE(fit->translation.isApprox(truth.translation, 1e-12));
  EXPECT_EQ(fit->scale, 1.0);
  EXPECT_NEAR(fit->rotation.determinant(), 1.0, 1e-12);
}

TEST(UmeyamaTest, RecoversSim3ScaleBothWays) {
  const Eigen::Matrix3Xd src = randomPoints(40, 2);
  const Similarity3 truth = knownTransform(2.5);
  const Eigen::Matrix3Xd dst = applyAll(truth, src);
  auto fit = umeyamaAlignment(src, dst, true);
  ASSERT_TRUE(fit.ok()) << fit.error();
  EXPECT_NEAR(fit->scale, 2.5, 1e-12);
  EXPECT_TRUE(fit->rotation.isApprox(truth.rotation, 1e-12));
  EXPECT_TRUE(fit->translation.isApprox(truth.translation, 1e-11));
  // The inverse direction gives the inverse scale.
  auto back = umeyamaAlignment(dst, src, true);
  ASSERT_TRUE(back.ok());
  EXPECT_NEAR(back->scale, 1.0 / 2.5, 1e-12);
}

TEST(UmeyamaTest, PlanarPointsGiveAProperRotation) {
  // Rank-2 cross-covariance: the rotation is still determined and must not be a
  // reflection (eq. 43's S matrix).
  const Eigen::Matrix3Xd src = randomPoints(30, 3, true);
  Similarity3 truth;
  truth.rotation = Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation = Eigen::Vector3d(1, 2, 0);
  auto fit = umeyamaAlignment(src, applyAll(truth, src), false);
  ASSERT_TRUE(fit.ok()) << fit.error();
  EXPECT_TRUE(fit->rotation.isApprox(truth.rotation, 1e-12));
  EXPECT_NEAR(fit->rotation.determinant(), 1.0, 1e-12);
}

TEST(UmeyamaTest, DegenerateInputsAreErrors) {
  Eigen::Matrix3Xd line(3, 5);
  for (int i = 0; i < 5; ++i) line.col(i) = Eigen::Vector3d(i, 2.0 * i, 0);
  auto r = umeyamaAlignment(line, line, false);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("degenerate"), std::string::npos) << r.error();
  EXPECT_FALSE(
      umeyamaAlignment(Eigen::Matrix3Xd::Zero(3, 1), Eigen::Matrix3Xd::Zero(3, 1), false).ok());
  EXPECT_FALSE(
      umeyamaAlignment(Eigen::Matrix3Xd::Zero(3, 3), Eigen::Matrix3Xd::Zero(3, 4), false).ok());
}

TEST(AlignmentTest, ModesAndFirstN) {
  std::vector<core::Pose3> gt, est;
  const Similarity3 truth = knownTransform(1.0);
  const core::Pose3 T(truth.rotation, truth.translation);
  const Eigen::Matrix3Xd pts = randomPoints(20, 4);
  for (int i = 0; i < 20; ++i) {
    const core::Pose3 e(Eigen::Quaterniond(Eigen::AngleAxisd(0.1 * i, Eigen::Vector3d::UnitZ())),
                        Eigen::Vector3d(pts.col(i)));
    est.push_back(e);
    gt.push_back(T * e);
  }
  auto none = computeAlignment(gt, est, AlignmentMode::kNone);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->rotation.isIdentity());
  auto se3 = computeAlignment(gt, est, AlignmentMode::kSE3);
  ASSERT_TRUE(se3.ok());
  EXPECT_TRUE(se3->apply(est[7]).isApprox(gt[7], 1e-10));
  // Corrupt the tail: a fit on the first 10 pairs is still exact.
  for (int i = 10; i < 20; ++i) gt[static_cast<std::size_t>(i)] = core::Pose3();
  auto first = computeAlignment(gt, est, AlignmentMode::kSE3, 10);
  ASSERT_TRUE(first.ok());
  EXPECT_TRUE(first->apply(est[3]).isApprox(gt[3], 1e-10));
  // Origin: the first poses coincide exactly, rotation included.
  auto origin = computeAlignment(gt, est, AlignmentMode::kOrigin);
  ASSERT_TRUE(origin.ok());
  EXPECT_TRUE(origin->apply(est[0]).isApprox(gt[0], 1e-12));
  EXPECT_FALSE(computeAlignment(gt, {}, AlignmentMode::kSE3).ok());
}

TEST(AlignmentTest, ModeNames) {
  for (auto m :
       {AlignmentMode::kNone, AlignmentMode::kSE3, AlignmentMode::kSim3, AlignmentMode::kOrigin}) {
    EXPECT_EQ(*parseAlignmentMode(alignmentModeName(m)), m);
  }
  EXPECT_FALSE(parseAlignmentMode("horn").ok());
}

}  // namespace
}  // namespace omnimapper::eval
