// Tests of omnimapper/core/math/pose3.h: SE(3) group laws, Exp/Log (against the
// matrix exponential, round trips near zero and near pi), Adjoint, the
// optimiser's retraction and its inverse, and interpolation.
#include "omnimapper/core/math/pose3.h"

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

Eigen::Matrix4d hatSe3(const Vector6d& xi) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m.topLeftCorner<3, 3>() = hat(xi.tail<3>());
  m.topRightCorner<3, 1>() = xi.head<3>();
  return m;
}

Vector6d twist(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  Vector6d xi;
  xi << rho, phi;
  return xi;
}

// Twists whose rotation spans near-zero, ordinary and near-pi angles.
std::vector<Vector6d> testTwists(Random& rng) {
  std::vector<Vector6d> out;
  for (double angle : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 0.3, 1.0, 2.5, M_PI - 1e-4, M_PI - 1e-6}) {
    for (int i = 0; i < 10; ++i)
      out.push_back(twist(rng.vec3(3.0), rng.rotationVector(angle, angle)));
  }
  for (int i = 0; i < kTrials; ++i) {
    out.push_back(twist(rng.vec3(3.0), rng.rotationVector(0.0, M_PI - 1e-3)));
  }
  return out;
}

TEST(Pose3Test, ConstructionAndLayout) {
  const Eigen::Quaterniond q = expQuaternion(Eigen::Vector3d(0.1, -0.2, 0.3));
  const Eigen::Vector3d t(1.0, 2.0, 3.0);
  // The quaternion is normalised on construction.
  const Pose3 p(Eigen::Quaterniond(2.0 * q.coeffs()), t);
  EXPECT_NEAR(p.rotation().norm(), 1.0, 1e-15);
  double a[7];
  p.toArray(a);
  EXPECT_EQ(a[0], 1.0);
  EXPECT_EQ(a[1], 2.0);
  EXPECT_EQ(a[2], 3.0);
  EXPECT_NEAR(a[3], q.x(), 1e-15);
  EXPECT_NEAR(a[4], q.y(), 1e-15);
  EXPECT_NEAR(a[5], q.z(), 1e-15);
  EXPECT_NEAR(a[6], q.w(), 1e-15);
  EXPECT_TRUE(posesNear(Pose3::fromArray(a), p, 1e-15));
  EXPECT_TRUE(posesNear(Pose3::fromMatrix(p.matrix()), p, 1e-14));
  EXPECT_TRUE(posesNear(Pose3(p.rotationMatrix(), t), p, 1e-14));
  EXPECT_LT((p.matrix().topLeftCorner<3, 3>() - q.toRotationMatrix()).norm(), 1e-15);
  EXPECT_EQ(p.matrix()(3, 3), 1.0);
  EXPECT_EQ(p.matrix().row(3).head<3>().norm(), 0.0);
}

TEST(Pose3Test, ComposeMatchesMatricesAndIsAssociative) {
  Random rng(21);
  testing::expectComposeMatchesMatrices<Pose3>(rng, kTrials, [](const Pose3&) {});
}

TEST(Pose3Test, InverseAndBetween) {
  Random rng(22);
  testing::expectInverseAndBetween<Pose3>(rng, kTrials);
}

TEST(Pose3Test, ActionAndTransformToAreInverse) {
  Random rng(23);
  testing::expectActionAndTransformToAreInverse<Pose3>(rng, kTrials);
}

TEST(Pose3Test, ExpMatchesMatrixExponential) {
  Random rng(24);
  for (const Vector6d& xi : testTwists(rng)) {
    const Eigen::Matrix4d expected = hatSe3(xi).exp();
    EXPECT_LT((Pose3::Exp(xi).matrix() - expected).norm(), 1e-11) << xi.transpose();
    // Log of the true exponential recovers the twist (not only Log of our Exp).
    const Vector6d back = Pose3::fromMatrix(expected).Log();
    EXPECT_LT((back - xi).norm(), 1e-9 * std::max(1.0, xi.norm())) << xi.transpose();
  }
  // Pure translation and pure rotation.
  const Eigen::Vector3d rho(1.0, -2.0, 0.5), phi(0.3, 0.2, -0.1);
  EXPECT_TRUE(posesNear(Pose3::Exp(twist(rho, Eigen::Vector3d::Zero())),
                        Pose3(Eigen::Quaterniond::Identity(), rho), 1e-15));
  EXPECT_TRUE(posesNear(Pose3::Exp(twist(Eigen::Vector3d::Zero(), phi)),
                        Pose3(expQuaternion(phi), Eigen::Vector3d::Zero()), 1e-15));
  // A screw along z: quarter turn about z with unit-radius arc in the plane and rise 1.
  const Pose3 s = Pose3::Exp(
      twist(Eigen::Vector3d(M_PI / 2.0, 0.0, 1.0), Eigen::Vector3d(0.0, 0.0, M_PI / 2.0)));
  EXPECT_LT((s.translation() - Eigen::Vector3d(1.0, 1.0, 1.0)).norm(), 1e-14);
}

TEST(Pose3Test, LogOfExpAndExpOfLog) {
  Random rng(25);
  for (const Vector6d& xi : testTwists(rng)) {
    const Vector6d back = Pose3::Exp(xi).Log();
    EXPECT_LT((back - xi).norm(), 1e-9 * std::max(1.0, xi.norm()))
        << xi.transpose() << " -> " << back.transpose();
  }
  testing::expectExpOfLog<Pose3>(rng, kTrials);
  // Exactly pi (w = 0): Log is still a preimage and has angle pi.
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const Pose3 half_turn(Eigen::Quaterniond(0.0, axis.x(), axis.y(), axis.z()),
                        Eigen::Vector3d(0.5, 1.0, -1.5));
  EXPECT_NEAR(half_turn.Log().tail<3>().norm(), M_PI, 1e-14);
  EXPECT_TRUE(posesNear(Pose3::Exp(half_turn.Log()), half_turn, 1e-12));
  // A stored quaternion with w < 0 is the same pose.
  const Pose3 T = rng.pose3();
  const Pose3 T_neg(Eigen::Quaterniond(-T.rotation().coeffs()), T.translation());
  EXPECT_LT((T.Log() - T_neg.Log()).norm(), 1e-12);
  // Near zero the log is accurate relative to the (tiny) twist.
  const Vector6d tiny =
      twist(Eigen::Vector3d(1e-10, -2e-10, 3e-11), Eigen::Vector3d(-3e-11, 1e-11, 2e-10));
  EXPECT_LT((Pose3::Exp(tiny).Log() - tiny).norm(), 1e-13 * tiny.norm());
  EXPECT_EQ(Pose3().Log().norm(), 0.0);
}

TEST(Pose3Test, AdjointProperty) {
  Random rng(26);
  for (int i = 0; i < kTrials; ++i) {
    const Pose3 T = rng.pose3();
    const Vector6d xi = twist(rng.vec3(1.0), rng.rotationVector(0.0, 1.0));
    EXPECT_TRUE(posesNear(T * Pose3::Exp(xi), Pose3::Exp(T.Adjoint() * xi) * T, 1e-10));
    // Closed form [R, hat(t) R; 0, R] in (rho, phi) order.
    Matrix6d expected = Matrix6d::Zero();
    const Eigen::Matrix3d R = T.rotationMatrix();
    expected.topLeftCorner<3, 3>() = R;
    expected.topRightCorner<3, 3>() = hat(T.translation()) * R;
    expected.bottomRightCorner<3, 3>() = R;
    EXPECT_LT((T.Adjoint() - expected).norm(), 1e-13);
  }
}

TEST(Pose3Test, RetractLocalCoordinates) {
  Random rng(27);
  for (int i = 0; i < kTrials; ++i) {
    const Pose3 a = rng.pose3(), b = rng.pose3();
    const Vector6d d = twist(rng.vec3(2.0), rng.rotationVector(0.0, 3.0));
    // The documented decoupled increment: right multiplication by (Exp(d_phi), d_rho).
    const Pose3 increment(expQuaternion(d.tail<3>()), d.head<3>());
    EXPECT_TRUE(posesNear(a.retract(d), a * increment, 1e-12));
    EXPECT_LT((a.localCoordinates(a.retract(d)) - d).norm(), 1e-11);
    EXPECT_TRUE(posesNear(a.retract(a.localCoordinates(b)), b, 1e-12));
    EXPECT_LE(a.localCoordinates(b).tail<3>().norm(), M_PI + 1e-12);
  }
  const Pose3 p = rng.pose3();
  EXPECT_LT(p.localCoordinates(p).norm(), 1e-15);
  // The sign of the stored quaternion does not matter.
  const Pose3 p_neg(Eigen::Quaterniond(-p.rotation().coeffs()), p.translation());
  EXPECT_LT(p.localCoordinates(p_neg).norm(), 1e-15);
  EXPECT_TRUE(p.isApprox(p_neg, 1e-15));
}

TEST(Pose3Test, InterpolationEndpointsAndGeodesic) {
  Random rng(28);
  testing::expectGeodesicInterpolation<Pose3>(rng, kTrials);
}

TEST(Pose3Test, InterpolationInTime) {
  Random rng(29);
  testing::expectInterpolationInTime<Pose3>(rng, 100);
}

}  // namespace
}  // namespace omnimapper::core
