// Tests of omnimapper/core/math/so3.h: hat, Exp/Log on unit quaternions (round
// trips at random, near-zero and near-pi angles), the right Jacobian and its
// inverse against numeric differentiation, and wrapAngle.
#include "omnimapper/core/math/so3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "numeric_jacobian.h"

namespace omnimapper::core {
namespace {

using testing::numericDerivative;
using testing::Random;

double rotationDistance(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return (a.toRotationMatrix() - b.toRotationMatrix()).norm();
}

// Angles that exercise the branches: series at tiny angles, both sides of the
// 1e-8 switch, ordinary angles and the neighbourhood of pi.
std::vector<double> testAngles() {
  return {0.0, 1e-15, 1e-12, 1e-9, 0.99e-8, 1.01e-8,     1e-7,        1e-5,       1e-3,
          0.1, 0.5,   1.0,   2.0,  3.0,     M_PI - 1e-3, M_PI - 1e-6, M_PI - 1e-9};
}

TEST(So3Test, HatIsCrossProductAndSkew) {
  Random rng(1);
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector3d a = rng.vec3(3.0), b = rng.vec3(3.0);
    EXPECT_LT((hat(a) * b - a.cross(b)).norm(), 1e-14);
    EXPECT_EQ((hat(a) + hat(a).transpose()).norm(), 0.0);
  }
}

TEST(So3Test, ExpMatchesAngleAxis) {
  Random rng(2);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d phi = rng.rotationVector(0.0, 2.0 * M_PI);
    const Eigen::Quaterniond q = expQuaternion(phi);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    const Eigen::Matrix3d expected =
        phi.norm() > 0 ? Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix()
                       : Eigen::Matrix3d::Identity();
    EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-14) << phi.transpose();
  }
}

TEST(So3Test, ExpNearZeroIsAccurate) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  for (double theta : {1e-15, 1e-12, 1e-9, 0.99e-8, 1.01e-8, 1e-7}) {
    const Eigen::Quaterniond q = expQuaternion(theta * axis);
    // vec(q) = sin(theta/2) axis, w = cos(theta/2), to full relative precision.
    EXPECT_LE((q.vec() - std::sin(0.5 * theta) * axis).norm(), 1e-15 * theta) << theta;
    EXPECT_NEAR(q.w(), std::cos(0.5 * theta), 1e-16);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
  }
  const Eigen::Quaterniond id = expQuaternion(Eigen::Vector3d::Zero());
  EXPECT_EQ(id.w(), 1.0);
  EXPECT_EQ(id.vec().norm(), 0.0);
}

TEST(So3Test, LogOfExpRoundTrip) {
  Random rng(3);
  for (double theta : testAngles()) {
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d phi = rng.rotationVector(theta, theta);
      const Eigen::Vector3d back = logQuaternion(expQuaternion(phi));
      // Relative precision at small angles, absolute at large ones.
      EXPECT_LE((back - phi).norm(), 1e-14 * theta)
          << "theta=" << theta << " phi=" << phi.transpose() << " back=" << back.transpose();
    }
  }
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d phi = rng.rotationVector(0.0, M_PI - 1e-6);
    EXPECT_LT((logQuaternion(expQuaternion(phi)) - phi).norm(), 1e-13);
  }
}

TEST(So3Test, ExpOfLogRoundTripIncludingPi) {
  Random rng(4);
  for (int i = 0; i < 1000; ++i) {
    // Arbitrary unit quaternions, either sign of w.
    Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
    q.normalize();
    const Eigen::Vector3d phi = logQuaternion(q);
    EXPECT_LE(phi.norm(), M_PI + 1e-12);
    EXPECT_LT(rotationDistance(expQuaternion(phi), q), 1e-13);
  }
  // Exactly pi (w = 0): the angle is pi and Exp gives the rotation back.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.4, 1.2).normalized();
  const Eigen::Quaterniond q_pi(0.0, axis.x(), axis.y(), axis.z());
  const Eigen::Vector3d phi = logQuaternion(q_pi);
  EXPECT_NEAR(phi.norm(), M_PI, 1e-14);
  EXPECT_LT(rotationDistance(expQuaternion(phi), q_pi), 1e-14);
}

TEST(So3Test, LogIgnoresQuaternionSign) {
  Random rng(5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Quaterniond q = expQuaternion(rng.rotationVector(0.0, M_PI - 1e-3));
    Eigen::Quaterniond neg = q;
    neg.coeffs() = -q.coeffs();
    EXPECT_LT((logQuaternion(q) - logQuaternion(neg)).norm(), 1e-14);
  }
  // The angle of a w < 0 quaternion is reported in [0, pi], not (pi, 2pi).
  const Eigen::Quaterniond q = expQuaternion(Eigen::Vector3d(0.0, 0.0, 2.0 * M_PI - 0.5));
  EXPECT_LT(q.w(), 0.0);
  EXPECT_LT((logQuaternion(q) - Eigen::Vector3d(0.0, 0.0, -0.5)).norm(), 1e-14);
}

TEST(So3Test, RightJacobianMatchesNumeric) {
  Random rng(6);
  for (double theta : testAngles()) {
    if (theta > M_PI - 1e-4) continue;  // the numeric Log is not smooth across pi
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d phi = rng.rotationVector(theta, theta);
      // Exp(phi + d) = Exp(phi) Exp(Jr d)  =>  Jr = d Log(Exp(phi)^-1 Exp(phi + d)) / d d.
      const Eigen::Quaterniond q0_inv = expQuaternion(phi).conjugate();
      const Eigen::MatrixXd numeric = numericDerivative(
          [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
            return logQuaternion(q0_inv * expQuaternion(phi + Eigen::Vector3d(d)));
          },
          3);
      EXPECT_LT((rightJacobianSO3(phi) - numeric).cwiseAbs().maxCoeff(), 1e-8)
          << "theta=" << theta << "\n"
          << rightJacobianSO3(phi) << "\nnumeric\n"
          << numeric;
    }
  }
}

TEST(So3Test, RightJacobianInverseMatchesNumericAndInverts) {
  Random rng(7);
  for (double theta : testAngles()) {
    if (theta > M_PI - 1e-4) continue;
    for (int i = 0; i < 5; ++i) {
      const Eigen::Vector3d phi = rng.rotationVector(theta, theta);
      // Log(Exp(phi) Exp(d)) = phi + Jr^-1(phi) d + O(d^2).
      const Eigen::Quaterniond q0 = expQuaternion(phi);
      const Eigen::MatrixXd numeric = numericDerivative(
          [&](const Eigen::VectorXd& d) -> Eigen::VectorXd {
            return logQuaternion(q0 * expQuaternion(Eigen::Vector3d(d)));
          },
          3);
      const Eigen::Matrix3d jr_inv = rightJacobianInverseSO3(phi);
      EXPECT_LT((jr_inv - numeric).cwiseAbs().maxCoeff(), 1e-7) << "theta=" << theta;
      EXPECT_LT((jr_inv * rightJacobianSO3(phi) - Eigen::Matrix3d::Identity()).norm(), 1e-12)
          << "theta=" << theta;
    }
  }
  // Both sides of the small-angle switch (theta^2 < 1e-10) agree with the
  // series: Jr = I - (1/2 - t^2/24) W + (1/6 - t^2/120) W^2,
  // Jr^-1 = I + W/2 + (1/12 + t^2/720) W^2 (truncation O(t^4) ~ 1e-20 here).
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, 3).normalized();
  for (double t : {0.5e-5, 0.99e-5, 1.01e-5, 2e-5}) {
    const Eigen::Matrix3d W = hat(t * axis);
    const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d jr = I - (0.5 - t * t / 24.0) * W + (1.0 / 6.0 - t * t / 120.0) * W * W;
    const Eigen::Matrix3d jr_inv = I + 0.5 * W + (1.0 / 12.0 + t * t / 720.0) * W * W;
    // The closed form above the switch loses ~eps/t^2 * t to cancellation in 1 - cos.
    const double tol = t * t < 1e-10 ? 1e-15 : 1e-10;
    EXPECT_LT((rightJacobianSO3(t * axis) - jr).cwiseAbs().maxCoeff(), tol) << t;
    EXPECT_LT((rightJacobianInverseSO3(t * axis) - jr_inv).cwiseAbs().maxCoeff(), 1e-15) << t;
  }
}

TEST(So3Test, WrapAngle) {
  EXPECT_DOUBLE_EQ(wrapAngle(0.5), 0.5);
  EXPECT_DOUBLE_EQ(wrapAngle(-0.5), -0.5);
  EXPECT_EQ(wrapAngle(M_PI), M_PI);
  EXPECT_EQ(wrapAngle(-M_PI), M_PI);  // the interval is (-pi, pi]
  EXPECT_NEAR(wrapAngle(2.0 * M_PI + 0.25), 0.25, 1e-15);
  EXPECT_NEAR(wrapAngle(-2.0 * M_PI - 0.25), -0.25, 1e-15);
  EXPECT_NEAR(wrapAngle(4.0), 4.0 - 2.0 * M_PI, 1e-15);
  EXPECT_NEAR(wrapAngle(-4.0), 2.0 * M_PI - 4.0, 1e-15);
  EXPECT_NEAR(wrapAngle(101.0 * M_PI + 0.1), -M_PI + 0.1, 1e-12);
  Random rng(8);
  for (int i = 0; i < 2000; ++i) {
    const double a = rng.uniform(-100.0, 100.0);
    const double w = wrapAngle(a);
    EXPECT_GT(w, -M_PI);
    EXPECT_LE(w, M_PI);
    EXPECT_NEAR(std::cos(w), std::cos(a), 1e-12);
    EXPECT_NEAR(std::sin(w), std::sin(a), 1e-12);
  }
}

}  // namespace
}  // namespace omnimapper::core
