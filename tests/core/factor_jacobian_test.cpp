// Every factor in omnimapper::core: the whitened residual of evaluate()
// equals R e(x) with e(x) written independently from the header's formula,
// and its analytic whitened tangent Jacobians equal central numeric
// differentiation through core::retract (numeric_jacobian.h), at many random
// points (fixed seeds) with full, non-diagonal information matrices.
//
// Also: BetweenPose3Factor's error is g2o's EDGE_SE3:QUAT error, chi2 does not
// depend on the sign of any stored quaternion, BetweenPose2Factor wraps the
// angle, evaluate() leaves the robust kernel to the backend, null Jacobian
// blocks are allowed, and RangeBearingFactor2 fails at the sensor origin.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <memory>
#include <type_traits>
#include <vector>

#include "numeric_jacobian.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/linearized_factor.h"
#include "omnimapper/core/graph/pose_point_factor.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/core/graph/range_bearing_factor.h"

namespace omnimapper::core {
namespace {

using testing::evaluateFactor;
using testing::jacobiansMatchNumeric;
using testing::Random;
using testing::retracted;

constexpr int kPoints = 200;  // random linearisation points per factor

/// A full (non-diagonal) information matrix with eigenvalues in [0.5, 50].
NoiseModel fullNoise(Random& rng, int dim) {
  auto m = NoiseModel::fromInformation(rng.spd(dim, 0.5, 50.0));
  EXPECT_TRUE(m.ok()) << m.error();
  return *m;
}

Eigen::VectorXd whiten(const NoiseModel& noise, Eigen::VectorXd e) {
  noise.whitenInPlace(e.data());
  return e;
}

/// The factor's whitened residual equals R * expected_error.
::testing::AssertionResult residualIs(const Factor& f, const std::vector<Variable>& x,
                                      const Eigen::VectorXd& expected_error, double tol = 1e-10) {
  const auto ev = evaluateFactor(f, x, false);
  if (!ev.ok) return ::testing::AssertionFailure() << f.typeName() << ": evaluate() failed";
  const Eigen::VectorXd expected = whiten(f.noiseModel(), expected_error);
  const double err = (ev.residual - expected).cwiseAbs().maxCoeff();
  if (err <= tol * std::max(1.0, expected.cwiseAbs().maxCoeff()))
    return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << f.typeName() << ": residual " << ev.residual.transpose()
                                       << "\nexpected R e = " << expected.transpose()
                                       << "\n(e = " << expected_error.transpose() << ")";
}

Variable pose2Var(const Pose2& p) { return Variable::fromPose2(p); }
Variable pose3Var(const Pose3& p) { return Variable::fromPose3(p); }
Variable poseVar(const Pose2& p) { return pose2Var(p); }
Variable poseVar(const Pose3& p) { return pose3Var(p); }

/// A small random motion (rotation up to max_angle).
Pose3 perturbation3(Random& rng, double t, double max_angle) { return rng.pose3(t, max_angle); }

/// The same pose with its quaternion stored with the opposite sign.
Variable flippedQuaternion(const Pose3& p) {
  Variable v = Variable::fromPose3(p);
  v.mutableValue().tail<4>() *= -1.0;
  return v;
}

// ---- PriorFactor --------------------------------------------------------------

TEST(FactorJacobianTest, PriorPose2) {
  Random rng(101);
  for (int i = 0; i < kPoints; ++i) {
    const Pose2 z = rng.pose2();
    const Pose2 x = z.retract(rng.uniformVector(3, -1.5, 1.5));
    const PriorFactor f(X(0), pose2Var(z), fullNoise(rng, 3));
    const std::vector<Variable> xs = {pose2Var(x)};
    EXPECT_TRUE(residualIs(f, xs, z.localCoordinates(x)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
  }
}

TEST(FactorJacobianTest, PriorPose3) {
  Random rng(102);
  for (int i = 0; i < kPoints; ++i) {
    const Pose3 z = rng.pose3();
    const Pose3 x = z * perturbation3(rng, 2.0, 2.5);
    const PriorFactor f(X(0), pose3Var(z), fullNoise(rng, 6));
    const std::vector<Variable> xs = {pose3Var(x)};
    EXPECT_TRUE(residualIs(f, xs, z.localCoordinates(x)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
    // Either sign of the estimate's quaternion: same residual, same Jacobian check.
    EXPECT_TRUE(residualIs(f, {flippedQuaternion(x)}, z.localCoordinates(x)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, {flippedQuaternion(x)}));
  }
}

TEST(FactorJacobianTest, PriorPointsAndVector) {
  Random rng(103);
  for (int i = 0; i < kPoints; ++i) {
    const Eigen::Vector2d z2 = rng.vec2(5.0), x2 = rng.vec2(5.0);
    const PriorFactor f2(L(0), Variable::fromPoint2(z2), fullNoise(rng, 2));
    EXPECT_TRUE(residualIs(f2, {Variable::fromPoint2(x2)}, x2 - z2));
    EXPECT_TRUE(jacobiansMatchNumeric(f2, {Variable::fromPoint2(x2)}));

    const Eigen::Vector3d z3 = rng.vec3(5.0), x3 = rng.vec3(5.0);
    const PriorFactor f3(L(1), Variable::fromPoint3(z3), fullNoise(rng, 3));
    EXPECT_TRUE(residualIs(f3, {Variable::fromPoint3(x3)}, x3 - z3));
    EXPECT_TRUE(jacobiansMatchNumeric(f3, {Variable::fromPoint3(x3)}));

    const Eigen::VectorXd zv = rng.uniformVector(6, -2, 2), xv = rng.uniformVector(6, -2, 2);
    const PriorFactor fv(B(0), Variable::fromVector(zv), fullNoise(rng, 6));
    EXPECT_TRUE(residualIs(fv, {Variable::fromVector(xv)}, xv - zv));
    EXPECT_TRUE(jacobiansMatchNumeric(fv, {Variable::fromVector(xv)}));
  }
}

// ---- Between factors --------------------------------------------------------------

Eigen::Vector3d betweenPose2Error(const Pose2& z, const Pose2& ti, const Pose2& tj) {
  // E = z^-1 Ti^-1 Tj with plain matrices; e = (t_E, wrap(theta_E)).
  const Eigen::Matrix3d E = z.matrix().inverse() * ti.matrix().inverse() * tj.matrix();
  return Eigen::Vector3d(E(0, 2), E(1, 2), wrapAngle(std::atan2(E(1, 0), E(0, 0))));
}

TEST(FactorJacobianTest, BetweenPose2) {
  Random rng(104);
  for (int i = 0; i < kPoints; ++i) {
    const Pose2 ti = rng.pose2(), tj = rng.pose2();
    // Measurements from exact to far off (error angles up to ~2.5 rad).
    const Pose2 z = ti.between(tj) * rng.pose2(i % 2 == 0 ? 0.1 : 2.0, i % 2 == 0 ? 0.1 : 2.5);
    const BetweenPose2Factor f(X(0), X(1), z, fullNoise(rng, 3));
    const std::vector<Variable> xs = {pose2Var(ti), pose2Var(tj)};
    EXPECT_TRUE(residualIs(f, xs, betweenPose2Error(z, ti, tj)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
  }
}

TEST(FactorJacobianTest, BetweenPose2WrapsAngle) {
  const BetweenPose2Factor f(X(0), X(1), Pose2(0.0, 0.0, 0.0), NoiseModel::unit(3));
  // theta_j - theta_i = -6.0 rad is a small rotation of 2 pi - 6 rad.
  const auto ev = evaluateFactor(f, {pose2Var(Pose2(0, 0, 3.0)), pose2Var(Pose2(0, 0, -3.0))});
  ASSERT_TRUE(ev.ok);
  EXPECT_NEAR(ev.residual[2], 2.0 * M_PI - 6.0, 1e-12);
  // Measurement near +pi, estimate near -pi: the error is 0.083 rad, not -6.2.
  const BetweenPose2Factor g(X(0), X(1), Pose2(0.0, 0.0, 3.1), NoiseModel::unit(3));
  const auto ev2 = evaluateFactor(g, {pose2Var(Pose2()), pose2Var(Pose2(0, 0, -3.1))});
  ASSERT_TRUE(ev2.ok);
  EXPECT_NEAR(ev2.residual[2], 2.0 * M_PI - 6.2, 1e-12);
  EXPECT_TRUE(jacobiansMatchNumeric(g, {pose2Var(Pose2()), pose2Var(Pose2(0, 0, -3.1))}));
}

/// g2o's EDGE_SE3:QUAT error written with Eigen only: E = z^-1 Ti^-1 Tj,
/// e = (t_E, vec(q_E)) with q_E normalised to w >= 0.
Vector6d g2oSe3QuatError(const Pose3& z, const Pose3& ti, const Pose3& tj) {
  const Eigen::Matrix4d E = z.matrix().inverse() * ti.matrix().inverse() * tj.matrix();
  Eigen::Quaterniond q(Eigen::Matrix3d(E.topLeftCorner<3, 3>()));
  q.normalize();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();
  Vector6d e;
  e << E.topRightCorner<3, 1>(), q.vec();
  return e;
}

TEST(FactorJacobianTest, BetweenPose3) {
  Random rng(105);
  for (int i = 0; i < kPoints; ++i) {
    const Pose3 ti = rng.pose3(), tj = rng.pose3();
    const Pose3 z =
        ti.between(tj) * perturbation3(rng, i % 2 == 0 ? 0.1 : 2.0, i % 2 == 0 ? 0.1 : 2.5);
    const BetweenPose3Factor f(X(0), X(1), z, fullNoise(rng, 6));
    const std::vector<Variable> xs = {pose3Var(ti), pose3Var(tj)};
    EXPECT_TRUE(residualIs(f, xs, g2oSe3QuatError(z, ti, tj)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
    // Estimates stored with w < 0 give the same residual and correct Jacobians.
    const std::vector<Variable> flipped = {flippedQuaternion(ti), flippedQuaternion(tj)};
    EXPECT_TRUE(residualIs(f, flipped, g2oSe3QuatError(z, ti, tj)));
    EXPECT_TRUE(jacobiansMatchNumeric(f, flipped));
  }
}

TEST(FactorJacobianTest, BetweenPose3MatchesG2oAtLargeRotationErrors) {
  // Rotation errors of 2.5..3.1 rad: q_E must be taken with w >= 0 whatever
  // the signs of the stored quaternions (g2o normalises the same way).
  Random rng(106);
  for (int i = 0; i < kPoints; ++i) {
    const Pose3 ti = rng.pose3(), tj = rng.pose3();
    const Pose3 err(expQuaternion(rng.rotationVector(2.5, 3.1)), rng.vec3(1.0));
    const Pose3 z = ti.between(tj) * err.inverse();  // so that E = err
    const BetweenPose3Factor f(X(0), X(1), z, NoiseModel::unit(6));
    const Vector6d expected = g2oSe3QuatError(z, ti, tj);
    EXPECT_GE(std::abs(expected.tail<3>().norm()), std::sin(1.25));
    EXPECT_TRUE(residualIs(f, {pose3Var(ti), pose3Var(tj)}, expected));
    EXPECT_TRUE(residualIs(f, {flippedQuaternion(ti), pose3Var(tj)}, expected));
    EXPECT_TRUE(residualIs(f, {pose3Var(ti), flippedQuaternion(tj)}, expected));
    const Pose3 z_flipped(Eigen::Quaterniond(-z.rotation().coeffs()), z.translation());
    const BetweenPose3Factor f_flipped(X(0), X(1), z_flipped, NoiseModel::unit(6));
    EXPECT_TRUE(residualIs(f_flipped, {pose3Var(ti), pose3Var(tj)}, expected));
  }
}

TEST(FactorJacobianTest, BetweenPose3Chi2IsG2oChi2AndSignInvariant) {
  Random rng(107);
  for (int i = 0; i < kPoints; ++i) {
    const Pose3 ti = rng.pose3(), tj = rng.pose3();
    const Pose3 z = ti.between(tj) * perturbation3(rng, 0.5, 0.8);
    const Eigen::MatrixXd omega = rng.spd(6, 0.5, 500.0);
    const auto noise = NoiseModel::fromInformation(omega);
    ASSERT_TRUE(noise.ok());
    const BetweenPose3Factor f(X(0), X(1), z, *noise);
    const Vector6d e = g2oSe3QuatError(z, ti, tj);
    const double g2o_chi2 = e.dot(omega * e);
    Values values;
    values.insertPose3(X(0), ti);
    values.insertPose3(X(1), tj);
    EXPECT_NEAR(f.chi2(values), g2o_chi2, 1e-10 * std::max(1.0, g2o_chi2));
    // Flip the stored sign of the measurement and of each estimate.
    const Pose3 z_flipped(Eigen::Quaterniond(-z.rotation().coeffs()), z.translation());
    const BetweenPose3Factor f_flipped(X(0), X(1), z_flipped, *noise);
    Values flipped;
    flipped.insert(X(0), flippedQuaternion(ti));
    flipped.insert(X(1), flippedQuaternion(tj));
    EXPECT_NEAR(f_flipped.chi2(values), g2o_chi2, 1e-10 * std::max(1.0, g2o_chi2));
    EXPECT_NEAR(f.chi2(flipped), g2o_chi2, 1e-10 * std::max(1.0, g2o_chi2));
    EXPECT_NEAR(f_flipped.chi2(flipped), g2o_chi2, 1e-10 * std::max(1.0, g2o_chi2));
  }
}

TEST(FactorJacobianTest, BetweenVector) {
  Random rng(108);
  for (int i = 0; i < kPoints; ++i) {
    for (const VariableType& type : {VariableType::vector(6), VariableType::vector(1),
                                     VariableType::point3(), VariableType::point2()}) {
      const int n = type.tangentDim();
      const Eigen::VectorXd xi = rng.uniformVector(n, -3, 3), xj = rng.uniformVector(n, -3, 3);
      const Eigen::VectorXd z = rng.uniformVector(n, -3, 3);
      const BetweenVectorFactor f(B(0), B(1), type, z, fullNoise(rng, n));
      const std::vector<Variable> xs = {Variable(type, xi), Variable(type, xj)};
      EXPECT_TRUE(residualIs(f, xs, xj - xi - z)) << type.name();
      EXPECT_TRUE(jacobiansMatchNumeric(f, xs)) << type.name();
    }
  }
}

// ---- Position factors (GPS with a lever arm) -----------------------------------

// PositionFactor2/3 on random poses, lever arms and fixes (every other one
// far off): the residual is T * lever - z and the Jacobians match numeric ones.
template <typename Factor, typename Pose>
void expectPositionFactorsMatch(unsigned seed) {
  constexpr int D = std::is_same_v<Pose, Pose2> ? 2 : 3;
  Random rng(seed);
  for (int i = 0; i < kPoints; ++i) {
    const Pose T = rng.pose<Pose>();
    const Eigen::Matrix<double, D, 1> lever = rng.vec<D>(1.5);
    const Eigen::Matrix<double, D, 1> z = T * lever + rng.vec<D>(i % 2 == 0 ? 0.1 : 3.0);
    const Factor f(X(0), z, lever, fullNoise(rng, D));
    const std::vector<Variable> xs = {poseVar(T)};
    EXPECT_TRUE(residualIs(f, xs, T.translation() + T.rotationMatrix() * lever - z));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
  }
}

TEST(FactorJacobianTest, PositionFactor3WithLeverArm) {
  expectPositionFactorsMatch<PositionFactor3, Pose3>(109);
  // The lever arm is in the base frame: a 1 m x-offset on a base yawed by 90
  // degrees puts the antenna 1 m along world +y.
  const PositionFactor3 f(X(0), Eigen::Vector3d(10.0, 1.0, 0.0), Eigen::Vector3d(1.0, 0.0, 0.0),
                          NoiseModel::unit(3));
  const Pose3 yawed(expQuaternion(Eigen::Vector3d(0, 0, M_PI / 2)), Eigen::Vector3d(10, 0, 0));
  EXPECT_LT(evaluateFactor(f, {pose3Var(yawed)}, false).residual.norm(), 1e-14);
}

TEST(FactorJacobianTest, PositionFactor2WithLeverArm) {
  expectPositionFactorsMatch<PositionFactor2, Pose2>(110);
}

// ---- Pose-point landmark factors ----------------------------------------------

TEST(FactorJacobianTest, PosePointFactor2WithExtrinsic) {
  Random rng(111);
  for (int i = 0; i < kPoints; ++i) {
    const Pose2 T_wb = rng.pose2();
    const Pose2 T_bs = Pose2(rng.vec2(0.5), rng.uniform(-M_PI, M_PI));
    const Eigen::Vector2d l = rng.vec2(10.0);
    const Eigen::Vector2d z = T_bs.transformTo(T_wb.transformTo(l)) + rng.vec2(0.5);
    const PosePointFactor2 f(X(0), L(0), z, fullNoise(rng, 2), T_bs);
    const std::vector<Variable> xs = {pose2Var(T_wb), Variable::fromPoint2(l)};
    // e = T_bs^-1 (T_wb^-1 l) - z, written with matrices.
    const Eigen::Vector3d p =
        (T_wb.matrix() * T_bs.matrix()).inverse() * Eigen::Vector3d(l.x(), l.y(), 1.0);
    EXPECT_TRUE(residualIs(f, xs, p.head<2>() - z));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
  }
}

TEST(FactorJacobianTest, PosePointFactor3WithExtrinsic) {
  Random rng(112);
  for (int i = 0; i < kPoints; ++i) {
    const Pose3 T_wb = rng.pose3();
    const Pose3 T_bs = rng.pose3(0.5, M_PI - 0.05);
    const Eigen::Vector3d l = rng.vec3(10.0);
    const Eigen::Vector3d z = T_bs.transformTo(T_wb.transformTo(l)) + rng.vec3(0.5);
    const PosePointFactor3 f(X(0), L(0), z, fullNoise(rng, 3), T_bs);
    const std::vector<Variable> xs = {pose3Var(T_wb), Variable::fromPoint3(l)};
    const Eigen::Vector4d p = (T_wb.matrix() * T_bs.matrix()).inverse() * l.homogeneous();
    EXPECT_TRUE(residualIs(f, xs, p.head<3>() - z));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
  }
}

// ---- Range-bearing ---------------------------------------------------------------

TEST(FactorJacobianTest, RangeBearingFactor2WithExtrinsic) {
  Random rng(113);
  int checked = 0;
  for (int i = 0; i < kPoints; ++i) {
    const Pose2 T_wb = rng.pose2();
    const Pose2 T_bs = i % 3 == 0 ? Pose2() : Pose2(rng.vec2(0.5), rng.uniform(-M_PI, M_PI));
    const Eigen::Vector2d l = rng.vec2(10.0);
    const Eigen::Vector2d p = T_bs.transformTo(T_wb.transformTo(l));
    if (p.norm() < 0.5) continue;  // keep the landmark away from the sensor origin
    const double bearing = wrapAngle(std::atan2(p.y(), p.x()) + rng.uniform(-0.5, 0.5));
    const double range = p.norm() + rng.uniform(-1.0, 1.0);
    const RangeBearingFactor2 f(X(0), L(0), bearing, range, fullNoise(rng, 2), T_bs);
    const std::vector<Variable> xs = {pose2Var(T_wb), Variable::fromPoint2(l)};
    const Eigen::Vector2d e(wrapAngle(std::atan2(p.y(), p.x()) - bearing), p.norm() - range);
    EXPECT_TRUE(residualIs(f, xs, e));
    EXPECT_TRUE(jacobiansMatchNumeric(f, xs));
    ++checked;
  }
  EXPECT_GT(checked, kPoints / 2);
}

TEST(FactorJacobianTest, RangeBearingWrapsBearingAndFailsAtOrigin) {
  // Landmark straight behind (bearing ~pi), measured at -3.1 rad: the error is
  // wrap(pi + 3.1) = 3.1 - pi = -0.04 rad, not 6.24.
  const RangeBearingFactor2 f(X(0), L(0), -3.1, 2.0, NoiseModel::unit(2));
  const auto ev =
      evaluateFactor(f, {pose2Var(Pose2()), Variable::fromPoint2(Eigen::Vector2d(-2, 1e-12))});
  ASSERT_TRUE(ev.ok);
  EXPECT_NEAR(ev.residual[0], 3.1 - M_PI, 1e-9);
  EXPECT_NEAR(ev.residual[1], 0.0, 1e-12);
  // A landmark exactly at the sensor origin (through the extrinsic) cannot be evaluated.
  const Pose2 T_wb(1.0, 2.0, 0.3), T_bs(0.5, -0.2, 1.0);
  const RangeBearingFactor2 g(X(0), L(0), 0.0, 1.0, NoiseModel::unit(2), T_bs);
  const Eigen::Vector2d origin = (T_wb * T_bs).translation();
  const auto at_origin = evaluateFactor(g, {pose2Var(T_wb), Variable::fromPoint2(origin)});
  EXPECT_FALSE(at_origin.ok);
}

// ---- LinearizedFactor ----------------------------------------------------------

TEST(FactorJacobianTest, LinearizedFactorMixedTypes) {
  Random rng(114);
  for (int i = 0; i < kPoints; ++i) {
    const std::vector<Variable> x0 = {pose3Var(rng.pose3()), pose2Var(rng.pose2()),
                                      Variable::fromPoint3(rng.vec3(5.0)),
                                      Variable::fromVector(rng.uniformVector(2, -1, 1))};
    const int n = 6 + 3 + 3 + 2;
    const int m = 9;
    Eigen::MatrixXd A(m, n);
    for (int c = 0; c < n; ++c) A.col(c) = rng.uniformVector(m, -3.0, 3.0);
    const Eigen::VectorXd b = rng.uniformVector(m, -1, 1);
    const LinearizedFactor f({X(0), X(1), L(0), B(0)}, x0, A, b);
    ASSERT_EQ(f.residualDim(), m);
    ASSERT_EQ(f.keys().size(), 4u);
    EXPECT_EQ(f.variableTypes()[0], VariableType::pose3());
    EXPECT_EQ(f.variableTypes()[3], VariableType::vector(2));
    // Estimates moved away from the linearisation point (rotations up to ~1.4 rad).
    std::vector<Variable> x;
    for (const Variable& v : x0) {
      x.push_back(retracted(v, rng.uniformVector(v.type().tangentDim(), -0.8, 0.8)));
    }
    Eigen::VectorXd stacked(n);
    int offset = 0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      const int d = x[k].type().tangentDim();
      Eigen::VectorXd lc(d);
      localCoordinates(x[k].type(), x0[k].data(), x[k].data(), lc.data());
      stacked.segment(offset, d) = lc;
      offset += d;
    }
    EXPECT_TRUE(residualIs(f, x, A * stacked + b));
    EXPECT_TRUE(jacobiansMatchNumeric(f, x));
    // At the linearisation point the residual is b and the Jacobian is A.
    EXPECT_TRUE(residualIs(f, x0, b));
    const auto at_x0 = evaluateFactor(f, x0);
    ASSERT_TRUE(at_x0.ok);
    offset = 0;
    for (std::size_t k = 0; k < x0.size(); ++k) {
      const int d = x0[k].type().tangentDim();
      EXPECT_LT((at_x0.jacobians[k] - A.middleCols(offset, d)).cwiseAbs().maxCoeff(), 1e-12);
      offset += d;
    }
  }
}

// ---- The harness itself --------------------------------------------------------

// PositionFactor3's error with a deliberately wrong rotation Jacobian: scaled
// by (1 + eps), or with the sign of a left instead of a right perturbation.
class WrongJacobianFactor : public Factor {
 public:
  WrongJacobianFactor(double scale, bool left_perturbation)
      : Factor({X(0)}, {VariableType::pose3()}, NoiseModel::unit(3)),
        scale_(scale),
        left_(left_perturbation) {}
  std::string typeName() const override { return "WrongJacobian"; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override {
    const Pose3 T = Pose3::fromArray(x[0]);
    const Eigen::Vector3d lever(0.5, -1.0, 2.0);
    Eigen::Map<Eigen::Vector3d>{error} = T * lever;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 6, Eigen::RowMajor>> J(jacobians[0]);
      const Eigen::Matrix3d R = T.rotationMatrix();
      J.leftCols<3>() = R;
      J.rightCols<3>() =
          left_ ? Eigen::Matrix3d(-hat(R * lever)) : Eigen::Matrix3d(-R * hat(lever));
      J.rightCols<3>() *= scale_;
    }
    return true;
  }

 private:
  double scale_;
  bool left_;
};

TEST(FactorJacobianTest, HarnessDetectsWrongJacobians) {
  Random rng(116);
  const std::vector<Variable> x = {pose3Var(rng.pose3())};
  EXPECT_TRUE(jacobiansMatchNumeric(WrongJacobianFactor(1.0, false), x));
  EXPECT_FALSE(jacobiansMatchNumeric(WrongJacobianFactor(1.0 + 1e-4, false), x));
  EXPECT_FALSE(jacobiansMatchNumeric(WrongJacobianFactor(1.0, true), x));
}

// ---- Factor base class behaviour ---------------------------------------------

TEST(FactorJacobianTest, NullJacobianBlocksAndChi2) {
  Random rng(115);
  const Pose3 ti = rng.pose3(), tj = rng.pose3();
  const BetweenPose3Factor f(X(3), X(4), ti.between(tj) * rng.pose3(0.3, 0.3), fullNoise(rng, 6));
  EXPECT_EQ(f.keys(), (std::vector<Key>{X(3), X(4)}));
  EXPECT_EQ(f.residualDim(), 6);
  EXPECT_EQ(f.typeName(), "BetweenPose3");
  const std::vector<Variable> xs = {pose3Var(ti), pose3Var(tj)};
  const auto full = evaluateFactor(f, xs);
  ASSERT_TRUE(full.ok);
  // Only the second block requested.
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> j1;
  j1.setConstant(std::numeric_limits<double>::quiet_NaN());
  double* jacs[2] = {nullptr, j1.data()};
  const double* params[2] = {xs[0].data(), xs[1].data()};
  Vector6d r;
  ASSERT_TRUE(f.evaluate(params, r.data(), jacs));
  EXPECT_LT((r - full.residual).norm(), 1e-15);
  EXPECT_LT((Eigen::MatrixXd(j1) - full.jacobians[1]).norm(), 1e-15);
  // chi2 = |r|^2 through both entry points, and whitenedResidual = r.
  Values values;
  values.insertPose3(X(3), ti);
  values.insertPose3(X(4), tj);
  EXPECT_NEAR(f.chi2(params), full.residual.squaredNorm(), 1e-12 * full.residual.squaredNorm());
  EXPECT_NEAR(f.chi2(values), full.residual.squaredNorm(), 1e-12 * full.residual.squaredNorm());
  EXPECT_LT((f.whitenedResidual(values) - full.residual).norm(), 1e-15);
}

TEST(FactorJacobianTest, EvaluateDoesNotApplyTheRobustKernel) {
  // The kernel is the backend's job (factor.h); chi2 is g2o's, without it.
  const auto huber = RobustKernel::parse("huber:0.1");
  ASSERT_TRUE(huber.ok());
  const Pose2 ti(0, 0, 0), tj(5, 3, 1.0);
  const auto noise = NoiseModel::fromSigmas(Eigen::Vector3d(0.1, 0.2, 0.05));
  ASSERT_TRUE(noise.ok());
  const BetweenPose2Factor plain(X(0), X(1), Pose2(), *noise);
  const BetweenPose2Factor robust(X(0), X(1), Pose2(), *noise, *huber);
  EXPECT_EQ(robust.robustKernel().type(), RobustKernel::Type::kHuber);
  const std::vector<Variable> xs = {pose2Var(ti), pose2Var(tj)};
  const auto a = evaluateFactor(plain, xs), b = evaluateFactor(robust, xs);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_EQ((a.residual - b.residual).norm(), 0.0);
  EXPECT_EQ((a.jacobians[1] - b.jacobians[1]).norm(), 0.0);
  Values values;
  values.insertPose2(X(0), ti);
  values.insertPose2(X(1), tj);
  EXPECT_NEAR(robust.chi2(values), a.residual.squaredNorm(), 1e-9);
}

// A noise model of the wrong size would make evaluate() write past the
// residual buffer; constructors treat it as a broken invariant and abort
// (the message goes to the spdlog logger, so only the death is checked).
TEST(FactorDeathTest, NoiseDimensionMustMatchTheResidual) {
  const Variable pose3 = Variable::fromPose3(Pose3());
  EXPECT_DEATH(PriorFactor(X(0), pose3, NoiseModel::unit(3)), "");
  EXPECT_DEATH(
      PriorFactor(X(0), Variable::fromPoint2(Eigen::Vector2d::Zero()), NoiseModel::unit(3)), "");
  EXPECT_DEATH(BetweenPose2Factor(X(0), X(1), Pose2(), NoiseModel::unit(6)), "");
  EXPECT_DEATH(BetweenPose3Factor(X(0), X(1), Pose3(), NoiseModel::unit(3)), "");
  EXPECT_DEATH(BetweenVectorFactor(B(0), B(1), VariableType::vector(3), Eigen::VectorXd::Zero(2),
                                   NoiseModel::unit(3)),
               "");
  EXPECT_DEATH(BetweenVectorFactor(B(0), B(1), VariableType::vector(3), Eigen::VectorXd::Zero(3),
                                   NoiseModel::unit(4)),
               "");
  EXPECT_DEATH(
      PositionFactor3(X(0), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), NoiseModel::unit(2)),
      "");
  EXPECT_DEATH(
      PositionFactor2(X(0), Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), NoiseModel::unit(3)),
      "");
  EXPECT_DEATH(PosePointFactor2(X(0), L(0), Eigen::Vector2d::Zero(), NoiseModel::unit(3)), "");
  EXPECT_DEATH(PosePointFactor3(X(0), L(0), Eigen::Vector3d::Zero(), NoiseModel::unit(2)), "");
  EXPECT_DEATH(RangeBearingFactor2(X(0), L(0), 0.0, 1.0, NoiseModel::unit(3)), "");
  // A has 6 columns for a Pose2 (3) + Point2 (2) linearisation point.
  EXPECT_DEATH(LinearizedFactor(
                   {X(0), L(0)},
                   {Variable::fromPose2(Pose2()), Variable::fromPoint2(Eigen::Vector2d::Zero())},
                   Eigen::MatrixXd::Identity(6, 6), Eigen::VectorXd::Zero(6)),
               "");
  EXPECT_DEATH(LinearizedFactor({X(0)}, {Variable::fromPose2(Pose2())},
                                Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(2)),
               "");
  // The matching sizes construct fine.
  EXPECT_EQ(PriorFactor(X(0), pose3, NoiseModel::unit(6)).residualDim(), 6);
  EXPECT_EQ(LinearizedFactor({X(0)}, {Variable::fromPose2(Pose2())},
                             Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Zero(3))
                .residualDim(),
            3);
}

}  // namespace
}  // namespace omnimapper::core
