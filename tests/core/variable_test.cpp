// Tests of omnimapper/core/graph/variable.h: type sizes and names, the shared
// retraction and its inverse for every variable kind, the Jacobian of
// localCoordinates against numeric differentiation, typed views, validity.
#include "omnimapper/core/graph/variable.h"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

#include "numeric_jacobian.h"

namespace omnimapper::core {
namespace {

using testing::localCoordinatesOf;
using testing::numericDerivative;
using testing::Random;
using testing::retracted;

// A random variable of each kind, rotations up to `max_angle`.
std::vector<Variable> randomVariables(Random& rng, double max_angle = M_PI - 0.05) {
  return {Variable::fromPose2(rng.pose2(5.0, max_angle)),
          Variable::fromPose3(rng.pose3(5.0, max_angle)),
          Variable::fromPoint2(rng.vec2(5.0)),
          Variable::fromPoint3(rng.vec3(5.0)),
          Variable::fromVector(rng.uniformVector(1, -5.0, 5.0)),
          Variable::fromVector(rng.uniformVector(6, -5.0, 5.0)),
          Variable::fromVector(rng.uniformVector(15, -5.0, 5.0))};
}

TEST(VariableTest, TypeSizesAndNames) {
  EXPECT_EQ(VariableType::pose2().ambientDim(), 3);
  EXPECT_EQ(VariableType::pose2().tangentDim(), 3);
  EXPECT_EQ(VariableType::pose3().ambientDim(), 7);
  EXPECT_EQ(VariableType::pose3().tangentDim(), 6);
  EXPECT_EQ(VariableType::point2().ambientDim(), 2);
  EXPECT_EQ(VariableType::point2().tangentDim(), 2);
  EXPECT_EQ(VariableType::point3().ambientDim(), 3);
  EXPECT_EQ(VariableType::point3().tangentDim(), 3);
  EXPECT_EQ(VariableType::vector(9).ambientDim(), 9);
  EXPECT_EQ(VariableType::vector(9).tangentDim(), 9);
  EXPECT_EQ(VariableType::pose2().name(), "Pose2");
  EXPECT_EQ(VariableType::pose3().name(), "Pose3");
  EXPECT_EQ(VariableType::point2().name(), "Point2");
  EXPECT_EQ(VariableType::point3().name(), "Point3");
  EXPECT_EQ(VariableType::vector(4).name(), "Vector4");
  EXPECT_TRUE(VariableType::pose3().isPose());
  EXPECT_FALSE(VariableType::point3().isPose());
  EXPECT_EQ(VariableType::vector(3), VariableType::vector(3));
  EXPECT_NE(VariableType::vector(3), VariableType::vector(4));
  EXPECT_NE(VariableType::vector(3), VariableType::point3());
  EXPECT_EQ(VariableType::pose2(), VariableType::pose2());
}

TEST(VariableTest, FactoriesAndTypedViews) {
  const Pose2 p2(1.0, -2.0, 0.5);
  const Variable v2 = Variable::fromPose2(p2);
  EXPECT_EQ(v2.type(), VariableType::pose2());
  EXPECT_EQ(v2.value().size(), 3);
  EXPECT_TRUE(v2.pose2().isApprox(p2, 0.0));
  const Pose3 p3(expQuaternion(Eigen::Vector3d(0.1, 0.2, -0.3)), Eigen::Vector3d(1, 2, 3));
  const Variable v3 = Variable::fromPose3(p3);
  EXPECT_EQ(v3.type(), VariableType::pose3());
  ASSERT_EQ(v3.value().size(), 7);
  EXPECT_EQ(v3.value()[6], p3.rotation().w());  // (tx, ty, tz, qx, qy, qz, qw)
  EXPECT_EQ(v3.value()[0], 1.0);
  EXPECT_TRUE(v3.pose3().isApprox(p3, 1e-15));
  EXPECT_EQ(Variable::fromPoint2(Eigen::Vector2d(3, 4)).point2(), Eigen::Vector2d(3, 4));
  EXPECT_EQ(Variable::fromPoint3(Eigen::Vector3d(3, 4, 5)).point3(), Eigen::Vector3d(3, 4, 5));
  const Variable vec = Variable::fromVector(Eigen::VectorXd::LinSpaced(5, 0.0, 4.0));
  EXPECT_EQ(vec.type(), VariableType::vector(5));
  EXPECT_EQ(vec.value()[4], 4.0);
}

TEST(VariableTest, IsValid) {
  Random rng(31);
  for (const Variable& v : randomVariables(rng)) EXPECT_TRUE(v.isValid()) << v.type().name();
  Variable nan_point = Variable::fromPoint3(Eigen::Vector3d(1, 2, 3));
  nan_point.mutableValue()[1] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(nan_point.isValid());
  Variable inf_pose = Variable::fromPose2(Pose2(1, 2, 0.3));
  inf_pose.mutableValue()[0] = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(inf_pose.isValid());
  Variable bad_quat = Variable::fromPose3(Pose3());
  bad_quat.mutableValue()[6] = 2.0;  // |q| = 2
  EXPECT_FALSE(bad_quat.isValid());
  Variable nan_vec = Variable::fromVector(Eigen::VectorXd::Ones(4));
  nan_vec.mutableValue()[3] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(nan_vec.isValid());
}

TEST(VariableTest, RetractMatchesTypedRetraction) {
  Random rng(32);
  for (int i = 0; i < 200; ++i) {
    const Pose2 p2 = rng.pose2();
    const Eigen::Vector3d d2 = rng.vec3(1.0);
    EXPECT_TRUE(retracted(Variable::fromPose2(p2), d2).pose2().isApprox(p2.retract(d2), 1e-14));
    const Pose3 p3 = rng.pose3();
    Vector6d d3;
    d3 << rng.vec3(1.0), rng.rotationVector(0.0, 2.0);
    EXPECT_TRUE(retracted(Variable::fromPose3(p3), d3).pose3().isApprox(p3.retract(d3), 1e-14));
    // The retracted quaternion stays unit.
    EXPECT_NEAR(retracted(Variable::fromPose3(p3), d3).value().tail<4>().norm(), 1.0, 1e-14);
    const Eigen::Vector3d pt = rng.vec3(), dp = rng.vec3();
    EXPECT_LT((retracted(Variable::fromPoint3(pt), dp).point3() - (pt + dp)).norm(), 1e-15);
    const Eigen::VectorXd v = rng.uniformVector(7, -1, 1), dv = rng.uniformVector(7, -1, 1);
    EXPECT_LT((retracted(Variable::fromVector(v), dv).value() - (v + dv)).norm(), 1e-15);
  }
}

TEST(VariableTest, RetractInPlaceAliasing) {
  Random rng(33);
  for (const Variable& v : randomVariables(rng)) {
    const Eigen::VectorXd delta = rng.uniformVector(v.type().tangentDim(), -0.5, 0.5);
    const Variable expected = retracted(v, delta);
    Variable in_place = v;
    retract(in_place.type(), in_place.data(), delta.data(), in_place.data());
    EXPECT_LT((in_place.value() - expected.value()).norm(), 1e-15) << v.type().name();
  }
}

TEST(VariableTest, LocalCoordinatesInvertsRetract) {
  Random rng(34);
  for (int i = 0; i < 200; ++i) {
    for (const Variable& x0 : randomVariables(rng)) {
      const Eigen::VectorXd delta = rng.uniformVector(x0.type().tangentDim(), -1.0, 1.0);
      const Variable x = retracted(x0, delta);
      EXPECT_LT((localCoordinatesOf(x0, x) - delta).norm(), 1e-12) << x0.type().name();
      EXPECT_LT(localCoordinatesOf(x0, x0).norm(), 1e-15) << x0.type().name();
    }
  }
  // Pose3 with the quaternion stored as -q: zero distance.
  Random r2(35);
  const Pose3 p = r2.pose3();
  Variable neg = Variable::fromPose3(p);
  neg.mutableValue().tail<4>() *= -1.0;
  EXPECT_LT(localCoordinatesOf(Variable::fromPose3(p), neg).norm(), 1e-15);
}

TEST(VariableTest, LocalCoordinatesJacobianMatchesNumeric) {
  Random rng(36);
  for (int i = 0; i < 200; ++i) {
    const auto x0s = randomVariables(rng);
    for (const Variable& x0 : x0s) {
      const int n = x0.type().tangentDim();
      // x at a finite distance from x0 (rotation well below pi).
      const Variable x = retracted(x0, rng.uniformVector(n, -0.8, 0.8));
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> J(n, n);
      localCoordinatesJacobian(x0.type(), x0.data(), x.data(), J.data());
      const Eigen::MatrixXd numeric = numericDerivative(
          [&](const Eigen::VectorXd& eps) { return localCoordinatesOf(x0, retracted(x, eps)); }, n);
      EXPECT_LT((Eigen::MatrixXd(J) - numeric).cwiseAbs().maxCoeff(), 1e-7)
          << x0.type().name() << "\nanalytic\n"
          << J << "\nnumeric\n"
          << numeric;
      if (!x0.type().isPose()) {
        EXPECT_EQ((Eigen::MatrixXd(J) - Eigen::MatrixXd::Identity(n, n)).norm(), 0.0);
      }
    }
  }
}

}  // namespace
}  // namespace omnimapper::core
