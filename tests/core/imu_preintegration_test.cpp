// PreintegratedImu (imu_preintegration.h): closed-form motions, the bias
// Jacobians against numeric differentiation of a re-integration, the
// first-order bias correction against re-integration (quadratic error), the
// propagated covariance against Monte-Carlo, and bad input.
#include "omnimapper/core/graph/imu_preintegration.h"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>
#include <vector>

#include "imu_test_util.h"
#include "numeric_jacobian.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::core {
namespace {

using testing::ImuSampleValue;
using testing::preintegrate;
using testing::Random;
using testing::randomBias;
using testing::smoothImuSequence;

double rotationAngle(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return logQuaternion(a.conjugate() * b).norm();
}

// The 9-vector (Log(dR_a^T dR_b), dv_b - dv_a, dp_b - dp_a).
Vector9d deltaDifference(const PreintegratedDelta& a, const PreintegratedDelta& b) {
  Vector9d d;
  d << logQuaternion(a.dR.conjugate() * b.dR), b.dv - a.dv, b.dp - a.dp;
  return d;
}

PreintegratedDelta deltaOf(const PreintegratedImu& pim) {
  return {pim.deltaR(), pim.deltaV(), pim.deltaP()};
}

TEST(ImuPreintegrationTest, EmptyInterval) {
  const PreintegratedImu pim;
  EXPECT_EQ(pim.numSamples(), 0);
  EXPECT_EQ(pim.deltaT(), 0.0);
  EXPECT_TRUE(pim.covariance().isZero());
  NavState s;
  s.T_world_body = Pose3(expQuaternion(Eigen::Vector3d(0.1, 0.2, 0.3)), Eigen::Vector3d(1, 2, 3));
  s.velocity = Eigen::Vector3d(1, 0, 0);
  const NavState p = pim.predict(s, ImuBias());
  EXPECT_TRUE(p.T_world_body.isApprox(s.T_world_body, 1e-15));
  EXPECT_TRUE(p.velocity.isApprox(s.velocity));
}

// No rotation, constant specific force a: dv = a T and dp = a T^2 / 2 exactly
// (the zero-order-hold sums are exact for constant acceleration).
TEST(ImuPreintegrationTest, ConstantAccelerationIsExact) {
  const Eigen::Vector3d a(0.7, -1.2, 9.9);
  const double dt = 0.005;
  const int n = 200;
  ImuPreintegrationOptions o;
  PreintegratedImu pim(o);
  for (int k = 0; k < n; ++k) ASSERT_TRUE(pim.integrate(Eigen::Vector3d::Zero(), a, dt).ok());
  const double T = n * dt;
  EXPECT_NEAR(pim.deltaT(), T, 1e-12);
  EXPECT_EQ(pim.numSamples(), n);
  EXPECT_LT(rotationAngle(pim.deltaR(), Eigen::Quaterniond::Identity()), 1e-15);
  EXPECT_LT((pim.deltaV() - a * T).norm(), 1e-12);
  EXPECT_LT((pim.deltaP() - 0.5 * a * T * T).norm(), 1e-12);

  // Free fall plus thrust: an IMU at rest reads -g, so predict() keeps it at rest.
  PreintegratedImu rest(o);
  for (int k = 0; k < n; ++k)
    ASSERT_TRUE(rest.integrate(Eigen::Vector3d::Zero(), -o.gravity, dt).ok());
  NavState s;
  s.T_world_body = Pose3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 2, 3));
  const NavState p = rest.predict(s, ImuBias());
  EXPECT_LT((p.T_world_body.translation() - s.T_world_body.translation()).norm(), 1e-12);
  EXPECT_LT(p.velocity.norm(), 1e-12);
}

// Constant rotation rate w and specific force a along w: the rotation is Exp(w T) and the
// force does not turn, so dv = a T and dp = a T^2 / 2, exactly.
TEST(ImuPreintegrationTest, ConstantRotationIsExact) {
  const Eigen::Vector3d w(0.3, -0.5, 0.8);
  const Eigen::Vector3d a = 2.5 * w.normalized();
  const ImuBias bias = {Eigen::Vector3d(0.01, 0.02, -0.03), Eigen::Vector3d(0.1, -0.2, 0.05)};
  const double dt = 0.01;
  const int n = 150;
  PreintegratedImu pim(ImuPreintegrationOptions(), bias);
  // Measurements carry the bias; integrating at that bias removes it.
  for (int k = 0; k < n; ++k) ASSERT_TRUE(pim.integrate(w + bias.gyro, a + bias.accel, dt).ok());
  const double T = n * dt;
  EXPECT_LT(rotationAngle(pim.deltaR(), expQuaternion(w * T)), 1e-12);
  EXPECT_LT((pim.deltaV() - a * T).norm(), 1e-12);
  EXPECT_LT((pim.deltaP() - 0.5 * a * T * T).norm(), 1e-12);
}

// A coordinated turn (yaw rate w, forward speed s, level): the measurements are constant,
// the truth is a circle. Zero-order hold converges to it at first order in dt.
TEST(ImuPreintegrationTest, CoordinatedTurnConvergesToClosedForm) {
  const double w = 0.9, s = 2.0, T = 2.0;
  ImuPreintegrationOptions o;
  const Eigen::Vector3d gyro(0.0, 0.0, w);
  const Eigen::Vector3d accel = Eigen::Vector3d(0.0, w * s, 0.0) - o.gravity;  // w x u - R^T g
  NavState start;
  start.velocity = Eigen::Vector3d(s, 0.0, 0.0);
  const Eigen::Vector3d p_true(s / w * std::sin(w * T), s / w * (1.0 - std::cos(w * T)), 0.0);
  const Eigen::Vector3d v_true(s * std::cos(w * T), s * std::sin(w * T), 0.0);
  std::vector<double> errors;
  for (int n : {200, 400, 800}) {
    PreintegratedImu pim(o);
    for (int k = 0; k < n; ++k) ASSERT_TRUE(pim.integrate(gyro, accel, T / n).ok());
    const NavState end = pim.predict(start, ImuBias());
    EXPECT_LT(
        rotationAngle(end.T_world_body.rotation(), expQuaternion(Eigen::Vector3d(0, 0, w * T))),
        1e-12);
    errors.push_back((end.T_world_body.translation() - p_true).norm() +
                     (end.velocity - v_true).norm());
  }
  EXPECT_LT(errors.back(), 0.01);
  for (std::size_t i = 1; i < errors.size(); ++i) {
    const double ratio = errors[i] / errors[i - 1];
    EXPECT_GT(ratio, 0.45) << "halving dt: error ratio " << ratio;
    EXPECT_LT(ratio, 0.55) << "halving dt: error ratio " << ratio;
  }
}

// Appendix B Jacobians are the exact derivatives of the discrete preintegration: compare
// them with central differences of a full re-integration at bias_hat + delta.
TEST(ImuPreintegrationTest, BiasJacobiansMatchNumeric) {
  Random rng(1201);
  for (int trial = 0; trial < 20; ++trial) {
    const auto samples = smoothImuSequence(rng, 60 + 10 * trial, 0.005);
    const ImuBias bias_hat = randomBias(rng, 0.05, 0.3);
    ImuPreintegrationOptions o;
    const PreintegratedImu pim = preintegrate(samples, o, bias_hat);
    const PreintegratedDelta base = deltaOf(pim);
    auto f = [&](const Eigen::VectorXd& delta) -> Eigen::VectorXd {
      ImuBias b = bias_hat;
      b.gyro += delta.head<3>();
      b.accel += delta.tail<3>();
      return deltaDifference(base, deltaOf(preintegrate(samples, o, b)));
    };
    const Eigen::MatrixXd numeric = testing::numericDerivative(f, 6, 1e-6);
    Eigen::Matrix<double, 9, 6> analytic = Eigen::Matrix<double, 9, 6>::Zero();
    analytic.block<3, 3>(0, 0) = pim.dR_dbg();
    analytic.block<3, 3>(3, 0) = pim.dv_dbg();
    analytic.block<3, 3>(3, 3) = pim.dv_dba();
    analytic.block<3, 3>(6, 0) = pim.dp_dbg();
    analytic.block<3, 3>(6, 3) = pim.dp_dba();
    const double scale = std::max(1.0, testing::maxAbs(numeric));
    EXPECT_LT(testing::maxAbs(analytic - numeric), 1e-7 * scale) << "analytic:\n"
                                                                 << analytic << "\nnumeric:\n"
                                                                 << numeric;
  }
}

// corrected(b) (eq. 44) against re-integration at b: the error is second order in the bias
// change, so halving the change quarters it.
TEST(ImuPreintegrationTest, FirstOrderBiasCorrectionIsQuadratic) {
  Random rng(1202);
  for (int trial = 0; trial < 10; ++trial) {
    const auto samples = smoothImuSequence(rng, 200, 0.005);  // 1 s
    const ImuBias bias_hat = randomBias(rng, 0.02, 0.2);
    const ImuBias change = randomBias(rng, 0.02, 0.2);
    ImuPreintegrationOptions o;
    const PreintegratedImu pim = preintegrate(samples, o, bias_hat);
    std::vector<double> errors;
    for (double scale : {1.0, 0.5, 0.25}) {
      ImuBias b = bias_hat;
      b.gyro += scale * change.gyro;
      b.accel += scale * change.accel;
      const Vector9d diff = deltaDifference(pim.corrected(b), deltaOf(preintegrate(samples, o, b)));
      errors.push_back(diff.norm());
      // First order beats not correcting at all by far.
      const Vector9d uncorrected =
          deltaDifference(deltaOf(pim), deltaOf(preintegrate(samples, o, b)));
      EXPECT_LT(diff.norm(), 0.05 * uncorrected.norm());
    }
    EXPECT_LT(errors.front(), 1e-2);  // bias changes of 0.02 rad/s and 0.2 m/s^2 over 1 s
    for (std::size_t i = 1; i < errors.size(); ++i) {
      const double ratio = errors[i] / errors[i - 1];
      EXPECT_GT(ratio, 0.2) << ratio;
      EXPECT_LT(ratio, 0.3) << ratio;
    }
  }
}

// The propagated covariance against the spread of 4000 preintegrations of the same motion
// with white noise of density sigma drawn per sample as N(0, sigma^2 / dt).
TEST(ImuPreintegrationTest, CovarianceMatchesMonteCarlo) {
  Random rng(1203);
  ImuPreintegrationOptions o;
  o.gyro_noise_density = 5e-3;  // larger than EuRoC so that nonlinearity would show
  o.accel_noise_density = 5e-2;
  const double dt = 0.005;
  const auto samples = smoothImuSequence(rng, 100, dt);  // 0.5 s
  const ImuBias bias = randomBias(rng, 0.01, 0.1);
  const PreintegratedImu clean = preintegrate(samples, o, bias);
  const PreintegratedDelta truth = deltaOf(clean);
  const Matrix9d cov = clean.covariance();

  const int runs = 4000;
  const double sg = o.gyro_noise_density / std::sqrt(dt);
  const double sa = o.accel_noise_density / std::sqrt(dt);
  Matrix9d sample_cov = Matrix9d::Zero();
  for (int r = 0; r < runs; ++r) {
    PreintegratedImu pim(o, bias);
    for (const ImuSampleValue& s : samples) {
      const Eigen::Vector3d ng(rng.normal(sg), rng.normal(sg), rng.normal(sg));
      const Eigen::Vector3d na(rng.normal(sa), rng.normal(sa), rng.normal(sa));
      ASSERT_TRUE(pim.integrate(s.gyro + ng, s.accel + na, s.dt).ok());
    }
    const Vector9d e = deltaDifference(truth, deltaOf(pim));
    sample_cov += e * e.transpose() / runs;
  }
  // Whitened by the propagated covariance, the sample covariance is the identity up to
  // sampling error (about 1/sqrt(runs) = 0.016 per entry).
  const Eigen::LLT<Matrix9d> llt(cov);
  ASSERT_EQ(llt.info(), Eigen::Success);
  const Eigen::Matrix<double, 9, 9> L = llt.matrixL();
  const Matrix9d Linv = L.inverse();
  const Matrix9d whitened = Linv * sample_cov * Linv.transpose();
  EXPECT_LT(testing::maxAbs(whitened - Matrix9d::Identity()), 0.1) << whitened;
  EXPECT_NEAR(whitened.trace(), 9.0, 0.45);
  // And the diagonal itself (rad^2, (m/s)^2, m^2) within 10 %.
  for (int i = 0; i < 9; ++i) {
    EXPECT_NEAR(sample_cov(i, i) / cov(i, i), 1.0, 0.1) << "entry " << i;
  }
}

TEST(ImuPreintegrationTest, ResetStartsOver) {
  Random rng(1204);
  const auto samples = smoothImuSequence(rng, 50, 0.005);
  PreintegratedImu pim = preintegrate(samples, ImuPreintegrationOptions(), ImuBias());
  const ImuBias b = randomBias(rng, 0.01, 0.1);
  pim.reset(b);
  EXPECT_EQ(pim.numSamples(), 0);
  EXPECT_EQ(pim.deltaT(), 0.0);
  EXPECT_TRUE(pim.covariance().isZero());
  EXPECT_TRUE(pim.dp_dba().isZero());
  EXPECT_EQ(pim.biasHat().vector(), b.vector());
}

TEST(ImuPreintegrationTest, BadSamplesAreRejectedWithoutChange) {
  Random rng(1205);
  PreintegratedImu pim =
      preintegrate(smoothImuSequence(rng, 20, 0.005), ImuPreintegrationOptions(), ImuBias());
  const PreintegratedImu before = pim;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Eigen::Vector3d ok(0.1, 0.2, 9.8);
  EXPECT_FALSE(pim.integrate(ok, ok, 0.0).ok());
  EXPECT_FALSE(pim.integrate(ok, ok, -0.005).ok());
  EXPECT_FALSE(pim.integrate(ok, ok, nan).ok());
  EXPECT_FALSE(pim.integrate(Eigen::Vector3d(nan, 0, 0), ok, 0.005).ok());
  const Status st =
      pim.integrate(ok, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0), 0.005);
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("non-finite"), std::string::npos) << st.message();
  EXPECT_EQ(pim.numSamples(), before.numSamples());
  EXPECT_EQ(pim.deltaT(), before.deltaT());
  EXPECT_EQ(pim.deltaP(), before.deltaP());
  EXPECT_EQ(pim.covariance(), before.covariance());
}

TEST(ImuPreintegrationTest, OptionsValidate) {
  EXPECT_TRUE(ImuPreintegrationOptions().validate().ok());
  ImuPreintegrationOptions o;
  o.accel_random_walk = 0.0;
  const Status s = o.validate();
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("accel_random_walk"), std::string::npos) << s.message();
  o = ImuPreintegrationOptions();
  o.gyro_noise_density = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.validate().ok());
  o = ImuPreintegrationOptions();
  o.gravity.x() = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(o.validate().ok());
}

// predict() with an extrinsic: integrating in the IMU frame and mapping back equals
// predicting the IMU pose directly.
TEST(ImuPreintegrationTest, PredictWithExtrinsic) {
  Random rng(1206);
  const auto samples = smoothImuSequence(rng, 100, 0.005);
  ImuPreintegrationOptions with;
  with.T_body_imu = rng.pose3(0.3, 1.0);
  const ImuBias b = randomBias(rng, 0.01, 0.1);
  const PreintegratedImu pim_b = preintegrate(samples, with, b);
  const PreintegratedImu pim_i = preintegrate(samples, ImuPreintegrationOptions(), b);
  NavState body;
  body.T_world_body = rng.pose3(3.0, 2.0);
  body.velocity = rng.vec3(1.0);
  NavState imu = body;
  imu.T_world_body = body.T_world_body * with.T_body_imu;
  const NavState pb = pim_b.predict(body, b);
  const NavState pi = pim_i.predict(imu, b);
  EXPECT_TRUE((pb.T_world_body * with.T_body_imu).isApprox(pi.T_world_body, 1e-12));
  EXPECT_LT((pb.velocity - pi.velocity).norm(), 1e-12);
}

}  // namespace
}  // namespace omnimapper::core
