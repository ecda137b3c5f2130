// The Plane3 manifold (variable.h: S^2 x R) and the plane factors
// (plane_factors.h): group laws of the retraction, analytic Jacobians
// against numeric differentiation through core::retract, and the errors'
// values at known configurations.
#include "omnimapper/core/graph/plane_factors.h"

#include <gtest/gtest.h>

#include <cmath>

#include "numeric_jacobian.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core {
namespace {

using testing::jacobiansMatchNumeric;
using testing::localCoordinatesOf;
using testing::numericDerivative;
using testing::Random;
using testing::retracted;

Variable randomPlane(Random& rng, double max_d = 5.0) {
  Eigen::Vector3d n;
  do {
    n = rng.vec3(1.0);
  } while (n.norm() < 0.1);
  return Variable::fromPlane3(n, rng.uniform(-max_d, max_d));
}

Eigen::VectorXd res(const Factor& f, const Variable& a, const Variable& b) {
  return testing::evaluateFactor(f, {a, b}, false).residual;
}

TEST(Plane3Manifold, Sizes) {
  EXPECT_EQ(VariableType::plane3().ambientDim(), 4);
  EXPECT_EQ(VariableType::plane3().tangentDim(), 3);
  EXPECT_EQ(VariableType::plane3().name(), "Plane3");
  const Variable p = Variable::fromPlane3(Eigen::Vector3d(0, 0, 2), 4.0);
  EXPECT_TRUE(p.isValid());
  EXPECT_NEAR((p.plane3() - Eigen::Vector4d(0, 0, 1, 2)).norm(), 0.0, 1e-15);  // normalised
  Variable bad = p;
  bad.mutableValue()(0) = 0.5;  // normal no longer unit
  EXPECT_FALSE(bad.isValid());
}

TEST(Plane3Manifold, TangentBasisIsOrthonormalAndOrthogonalToN) {
  Random rng(1);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d n = randomPlane(rng).plane3().head<3>();
    const Eigen::Matrix<double, 3, 2> B = planeTangentBasis(n);
    EXPECT_LT((B.transpose() * B - Eigen::Matrix2d::Identity()).norm(), 1e-12);
    EXPECT_LT((B.transpose() * n).norm(), 1e-12);
    EXPECT_GT(B.col(0).cross(B.col(1)).dot(n), 0.999);  // (b1, b2, n) right-handed
  }
}

TEST(Plane3Manifold, RetractStaysOnManifoldAndMovesByTheAngle) {
  Random rng(2);
  for (int i = 0; i < 500; ++i) {
    const Variable x = randomPlane(rng);
    const Eigen::Vector3d delta = rng.vec3(1.0);
    const Variable y = retracted(x, delta);
    EXPECT_TRUE(y.isValid());
    // The exponential map moves the normal by |delta_n| radians along a great circle.
    const double angle =
        std::acos(std::clamp(x.plane3().head<3>().dot(y.plane3().head<3>()), -1.0, 1.0));
    EXPECT_NEAR(angle, delta.head<2>().norm(), 1e-9);
    EXPECT_NEAR(y.plane3()(3), x.plane3()(3) + delta(2), 1e-12);
  }
}

TEST(Plane3Manifold, LocalCoordinatesInvertRetract) {
  Random rng(3);
  for (int i = 0; i < 500; ++i) {
    const Variable x0 = randomPlane(rng);
    const Eigen::Vector3d delta = rng.uniformVector(3, -1.5, 1.5);  // |delta_n| < pi
    EXPECT_LT((localCoordinatesOf(x0, retracted(x0, delta)) - delta).norm(), 1e-9);
    EXPECT_LT(localCoordinatesOf(x0, x0).norm(), 1e-15);
    // And the other way: x0 (+) (x (-) x0) == x.
    const Variable x = randomPlane(rng);
    if (x0.plane3().head<3>().dot(x.plane3().head<3>()) < -0.99) continue;  // near antipodal
    EXPECT_LT((retracted(x0, localCoordinatesOf(x0, x)).value() - x.value()).norm(), 1e-9);
  }
}

TEST(Plane3Manifold, LocalCoordinatesJacobianMatchesNumeric) {
  Random rng(4);
  for (int i = 0; i < 300; ++i) {
    const Variable x0 = randomPlane(rng);
    const Variable x = retracted(x0, rng.uniformVector(3, -1.2, 1.2));
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> J;
    localCoordinatesJacobian(x0.type(), x0.data(), x.data(), J.data());
    const Eigen::MatrixXd numeric = numericDerivative(
        [&](const Eigen::VectorXd& eps) { return localCoordinatesOf(x0, retracted(x, eps)); }, 3);
    EXPECT_LT((Eigen::MatrixXd(J) - numeric).cwiseAbs().maxCoeff(), 1e-7) << "analytic\n"
                                                                          << J << "\nnumeric\n"
                                                                          << numeric;
  }
  // At x == x0 it is the identity.
  const Variable x0 = randomPlane(rng);
  Eigen::Matrix<double, 3, 3, Eigen::RowMajor> J;
  localCoordinatesJacobian(x0.type(), x0.data(), x0.data(), J.data());
  EXPECT_LT((Eigen::Matrix3d(J) - Eigen::Matrix3d::Identity()).norm(), 1e-12);
}

// ---- factors ------------------------------------------------------------------

TEST(PosePlaneFactor, ZeroErrorAtTheTrueConfigurationAndKnownOffsets) {
  // The floor z = 0 in the world (n = +z, d = 0) seen from a camera 1.5 m up.
  const Pose3 T_wb(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX())),
                   Eigen::Vector3d(0.2, -0.4, 1.5));
  const Eigen::Vector3d n_b = T_wb.rotationMatrix().transpose() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector4d z(n_b.x(), n_b.y(), n_b.z(), 1.5);
  const PosePlaneFactor f(X(0), Key('p', 0), z, NoiseModel::unit(3));
  const std::vector<Variable> x = {Variable::fromPose3(T_wb),
                                   Variable::fromPlane3(Eigen::Vector3d::UnitZ(), 0.0)};
  EXPECT_LT(res(f, x[0], x[1]).norm(), 1e-12);
  // Lift the camera 0.1 m: the plane is predicted 0.1 m farther.
  const Variable up =
      Variable::fromPose3(Pose3(T_wb.rotation(), T_wb.translation() + Eigen::Vector3d(0, 0, 0.1)));
  const Eigen::VectorXd e = res(f, up, x[1]);
  EXPECT_NEAR(e(2), 0.1, 1e-12);
  EXPECT_NEAR(e.head<2>().norm(), 0.0, 1e-12);
}

TEST(PosePlaneFactor, JacobiansMatchNumeric) {
  Random rng(5);
  for (int i = 0; i < 200; ++i) {
    const Variable pose = Variable::fromPose3(rng.pose3(3.0));
    const Variable plane = randomPlane(rng);
    // A measurement near the prediction (the factor's domain), noisy.
    const Pose3 T = pose.pose3();
    Eigen::Vector3d n =
        T.rotationMatrix().transpose() * plane.plane3().head<3>() + 0.1 * rng.vec3();
    n.normalize();
    const Eigen::Vector4d z(n.x(), n.y(), n.z(), rng.uniform(-3, 3));
    const Eigen::Matrix3d cov = testing::Random(10 + i).vec3().cwiseAbs().asDiagonal();
    auto noise = NoiseModel::fromCovariance(cov + 0.01 * Eigen::Matrix3d::Identity());
    ASSERT_TRUE(noise.ok());
    const PosePlaneFactor f(X(0), Key('p', 0), z, *noise);
    EXPECT_TRUE(jacobiansMatchNumeric(f, {pose, plane}, 1e-6));
  }
}

TEST(PlaneRelationFactors, JacobiansMatchNumeric) {
  Random rng(6);
  for (int i = 0; i < 200; ++i) {
    const Variable a = randomPlane(rng), b = randomPlane(rng);
    const Variable p = Variable::fromPoint3(rng.vec3(4.0));
    auto n1 = NoiseModel::isotropic(1, 0.02), n3 = NoiseModel::isotropic(3, 0.02);
    auto n4 = NoiseModel::fromSigmas(Eigen::Vector4d(0.02, 0.02, 0.02, 0.05));
    ASSERT_TRUE(n1.ok() && n3.ok() && n4.ok());
    const double s = rng.uniform(-1, 1) < 0 ? -1.0 : 1.0;
    EXPECT_TRUE(
        jacobiansMatchNumeric(PlanePerpendicularFactor(Key('p', 0), Key('p', 1), *n1), {a, b}));
    EXPECT_TRUE(
        jacobiansMatchNumeric(PlaneParallelFactor(Key('p', 0), Key('p', 1), s, *n3), {a, b}));
    EXPECT_TRUE(
        jacobiansMatchNumeric(PlaneCoplanarFactor(Key('p', 0), Key('p', 1), s, *n4), {a, b}));
    EXPECT_TRUE(jacobiansMatchNumeric(PointOnPlaneFactor(Key('l', 0), Key('p', 0), *n1), {p, a}));
  }
}

TEST(PlaneRelationFactors, ErrorsVanishExactlyWhenTheRelationHolds) {
  const Variable floor = Variable::fromPlane3(Eigen::Vector3d::UnitZ(), 0.0);
  const Variable wall = Variable::fromPlane3(Eigen::Vector3d::UnitX(), -2.0);
  const Variable ceiling = Variable::fromPlane3(-Eigen::Vector3d::UnitZ(), 2.5);  // faces down
  const Variable floor2 = Variable::fromPlane3(-Eigen::Vector3d::UnitZ(), 0.0);   // floor, flipped
  const Variable tilted =
      Variable::fromPlane3(Eigen::Vector3d(std::sin(0.1), 0, std::cos(0.1)), 0.0);
  const NoiseModel u1 = NoiseModel::unit(1), u3 = NoiseModel::unit(3), u4 = NoiseModel::unit(4);
  const Key a('p', 0), b('p', 1);
  EXPECT_NEAR(res(PlanePerpendicularFactor(a, b, u1), floor, wall).norm(), 0, 1e-15);
  EXPECT_NEAR(res(PlanePerpendicularFactor(a, b, u1), tilted, wall).norm(), std::sin(0.1), 1e-12);
  EXPECT_NEAR(res(PlaneParallelFactor(a, b, -1, u3), floor, ceiling).norm(), 0, 1e-15);
  EXPECT_NEAR(res(PlaneParallelFactor(a, b, 1, u3), floor, tilted).norm(), std::sin(0.1), 1e-12);
  // Coplanar: the floor and its flipped copy are one plane; the ceiling is 2.5 m off.
  EXPECT_NEAR(res(PlaneCoplanarFactor(a, b, -1, u4), floor, floor2).norm(), 0, 1e-15);
  EXPECT_NEAR(res(PlaneCoplanarFactor(a, b, -1, u4), floor, ceiling)(3), 2.5, 1e-12);
  const Variable on = Variable::fromPoint3(Eigen::Vector3d(2.0, 5.0, -1.0));
  EXPECT_NEAR(res(PointOnPlaneFactor(Key('l', 0), a, u1), on, wall)(0), 0, 1e-15);
  EXPECT_NEAR(res(PointOnPlaneFactor(Key('l', 0), a, u1), on, floor)(0), -1, 1e-15);
}

}  // namespace
}  // namespace omnimapper::core
