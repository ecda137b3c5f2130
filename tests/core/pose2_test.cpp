// Tests of omnimapper/core/math/pose2.h: SE(2) group laws, Exp/Log (against the
// matrix exponential, round trips near zero and near pi), Adjoint, the
// optimiser's retraction, interpolation and angle wrapping.
#include "omnimapper/core/math/pose2.h"

#include <gtest/gtest.h>

#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "numeric_jacobian.h"
#include "pose_checks.h"

namespace omnimapper::core {
namespace {

using testing::posesNear;
using testing::Random;

constexpr int kTrials = 500;

Eigen::Matrix3d hatSe2(const Eigen::Vector3d& xi) {
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  m(0, 1) = -xi.z();
  m(1, 0) = xi.z();
  m(0, 2) = xi.x();
  m(1, 2) = xi.y();
  return m;
}

// Twists whose rotation spans near-zero, ordinary and near-pi angles.
std::vector<Eigen::Vector3d> testTwists(Random& rng) {
  std::vector<Eigen::Vector3d> out;
  for (double w : {0.0, 1e-12, -1e-9, 1e-6, 0.3, -1.0, 2.5, M_PI - 1e-6, -(M_PI - 1e-9)}) {
    for (int i = 0; i < 10; ++i) out.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3), w);
  }
  for (int i = 0; i < kTrials; ++i) {
    out.emplace_back(rng.uniform(-3, 3), rng.uniform(-3, 3),
                     rng.uniform(-M_PI + 1e-3, M_PI - 1e-3));
  }
  return out;
}

TEST(Pose2Test, ConstructionWrapsAndLayout) {
  const Pose2 p(1.0, 2.0, 3.0 * M_PI / 2.0);
  EXPECT_NEAR(p.theta(), -M_PI / 2.0, 1e-15);
  EXPECT_EQ(Pose2(0, 0, -M_PI).theta(), M_PI);
  double a[3];
  Pose2(1.5, -2.5, 0.25).toArray(a);
  EXPECT_EQ(a[0], 1.5);
  EXPECT_EQ(a[1], -2.5);
  EXPECT_EQ(a[2], 0.25);
  EXPECT_TRUE(posesNear(Pose2::fromArray(a), Pose2(1.5, -2.5, 0.25), 0.0));
  const Eigen::Matrix3d m = Pose2(1.0, 2.0, 0.5).matrix();
  EXPECT_NEAR(m(0, 0), std::cos(0.5), 1e-16);
  EXPECT_NEAR(m(1, 0), std::sin(0.5), 1e-16);
  EXPECT_EQ(m(0, 2), 1.0);
  EXPECT_EQ(m(1, 2), 2.0);
  EXPECT_EQ(m(2, 2), 1.0);
}

TEST(Pose2Test, ComposeMatchesMatricesAndIsAssociative) {
  Random rng(11);
  testing::expectComposeMatchesMatrices<Pose2>(rng, kTrials, [](const Pose2& ab) {
    // Angles keep wrapping through composition.
    EXPECT_GT(ab.theta(), -M_PI);
    EXPECT_LE(ab.theta(), M_PI);
  });
  const Pose2 r(0, 0, 3.0);
  EXPECT_NEAR((r * r).theta(), 6.0 - 2.0 * M_PI, 1e-15);
}

TEST(Pose2Test, InverseAndBetween) {
  Random rng(12);
  testing::expectInverseAndBetween<Pose2>(rng, kTrials);
}

TEST(Pose2Test, ActionAndTransformToAreInverse) {
  Random rng(13);
  testing::expectActionAndTransformToAreInverse<Pose2>(rng, kTrials);
}

TEST(Pose2Test, ExpMatchesMatrixExponential) {
  Random rng(14);
  for (const Eigen::Vector3d& xi : testTwists(rng)) {
    const Eigen::Matrix3d expected = hatSe2(xi).exp();
    EXPECT_LT((Pose2::Exp(xi).matrix() - expected).norm(), 1e-11) << xi.transpose();
    // Log of the true exponential recovers the twist (not only Log of our Exp).
    const Pose2 from_matrix(Eigen::Vector2d(expected.topRightCorner<2, 1>()),
                            std::atan2(expected(1, 0), expected(0, 0)));
    EXPECT_LT((from_matrix.Log() - xi).norm(), 1e-9 * std::max(1.0, xi.norm())) << xi.transpose();
  }
  // Pure translation and pure rotation.
  EXPECT_TRUE(posesNear(Pose2::Exp(Eigen::Vector3d(1.0, -2.0, 0.0)), Pose2(1.0, -2.0, 0.0), 1e-15));
  EXPECT_TRUE(posesNear(Pose2::Exp(Eigen::Vector3d(0.0, 0.0, 0.7)), Pose2(0.0, 0.0, 0.7), 1e-15));
  // A quarter turn along a unit-radius arc, starting along +x: ends at (1, 1).
  const Pose2 q = Pose2::Exp(Eigen::Vector3d(M_PI / 2.0, 0.0, M_PI / 2.0));
  EXPECT_TRUE(posesNear(q, Pose2(1.0, 1.0, M_PI / 2.0), 1e-14));
}

TEST(Pose2Test, LogOfExpAndExpOfLog) {
  Random rng(15);
  for (const Eigen::Vector3d& xi : testTwists(rng)) {
    const Eigen::Vector3d back = Pose2::Exp(xi).Log();
    EXPECT_LT((back - xi).norm(), 1e-9 * std::max(1.0, xi.norm()))
        << xi.transpose() << " -> " << back.transpose();
  }
  testing::expectExpOfLog<Pose2>(rng, kTrials);
  // Exactly pi: Log is still a preimage.
  const Pose2 half_turn(1.0, -2.0, M_PI);
  EXPECT_TRUE(posesNear(Pose2::Exp(half_turn.Log()), half_turn, 1e-12));
  EXPECT_NEAR(std::abs(half_turn.Log().z()), M_PI, 1e-15);
  // Near zero the log is accurate relative to the (tiny) twist.
  const Eigen::Vector3d tiny(1e-10, -2e-10, 3e-11);
  EXPECT_LT((Pose2::Exp(tiny).Log() - tiny).norm(), 1e-13 * tiny.norm());
  EXPECT_EQ(Pose2().Log().norm(), 0.0);
}

TEST(Pose2Test, AdjointProperty) {
  Random rng(16);
  for (int i = 0; i < kTrials; ++i) {
    const Pose2 T = rng.pose2();
    const Eigen::Vector3d xi = rng.vec3(1.0);
    EXPECT_TRUE(posesNear(T * Pose2::Exp(xi), Pose2::Exp(T.Adjoint() * xi) * T, 1e-11));
  }
  // Closed form in (x, y, theta) order: [R, (y, -x); 0, 1].
  const Pose2 T(1.0, 2.0, 0.3);
  Eigen::Matrix3d expected = Eigen::Matrix3d::Identity();
  expected.topLeftCorner<2, 2>() = T.rotationMatrix();
  expected(0, 2) = 2.0;
  expected(1, 2) = -1.0;
  EXPECT_LT((T.Adjoint() - expected).norm(), 1e-15);
}

TEST(Pose2Test, RetractLocalCoordinates) {
  Random rng(17);
  for (int i = 0; i < kTrials; ++i) {
    const Pose2 a = rng.pose2(), b = rng.pose2();
    const Eigen::Vector3d d = rng.vec3(2.0);
    // The documented decoupled increment: translation in a's frame, angle added.
    const Pose2 r = a.retract(d);
    EXPECT_LT((r.translation() - (a.translation() + a.rotationMatrix() * d.head<2>())).norm(),
              1e-12);
    EXPECT_NEAR(wrapAngle(r.theta() - a.theta() - d.z()), 0.0, 1e-12);
    EXPECT_LT((a.localCoordinates(r) - d).norm(), 1e-12);
    EXPECT_TRUE(posesNear(a.retract(a.localCoordinates(b)), b, 1e-12));
    EXPECT_LE(std::abs(a.localCoordinates(b).z()), M_PI);
  }
  EXPECT_EQ(Pose2(1, 2, 3).localCoordinates(Pose2(1, 2, 3)).norm(), 0.0);
  // Across the +-pi seam the angle difference is the short way round.
  EXPECT_NEAR(Pose2(0, 0, 3.0).localCoordinates(Pose2(0, 0, -3.0)).z(), 2.0 * M_PI - 6.0, 1e-15);
}

TEST(Pose2Test, InterpolationEndpointsAndGeodesic) {
  Random rng(18);
  testing::expectGeodesicInterpolation<Pose2>(rng, kTrials);
}

TEST(Pose2Test, InterpolationInTime) {
  Random rng(19);
  testing::expectInterpolationInTime<Pose2>(rng, 100);
}

}  // namespace
}  // namespace omnimapper::core
