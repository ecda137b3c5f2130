// A visual-inertial-style graph through the Ceres backend: 20 s of synthetic
// motion, a biased and noisy IMU at 200 Hz, ImuFactors over 0.5 s between
// states (pose, velocity, bias) and bias random walks, the poses anchored to
// ground truth by priors of 1 cm / 0.01 rad. Starting from zero bias and
// zero velocity, the solve recovers the IMU biases and the velocities.
//
// The ground truth is generated with the zero-order-hold model the
// preintegration assumes (body rate and specific force constant over each
// 5 ms sample), so the only errors are the IMU noise and the anchoring.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "core/numeric_jacobian.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/graph/imu_factor.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper {
namespace {

using core::B;
using core::V;
using core::X;

struct Truth {
  std::vector<core::NavState> states;        // one per IMU sample, then the end
  std::vector<Eigen::Vector3d> gyro, accel;  // unbiased, noise-free
};

Truth simulate(int samples, double dt, const Eigen::Vector3d& gravity) {
  Truth t;
  core::NavState s;
  s.T_world_body = core::Pose3(core::expQuaternion(Eigen::Vector3d(0.1, -0.2, 0.5)),
                               Eigen::Vector3d(1.0, 2.0, 1.0));
  s.velocity = Eigen::Vector3d(0.5, 0.0, 0.1);
  for (int k = 0; k < samples; ++k) {
    const double tk = k * dt;
    const Eigen::Vector3d w(0.6 * std::sin(0.7 * tk), 0.5 * std::cos(0.5 * tk),
                            0.4 * std::sin(0.3 * tk + 1.0));
    const Eigen::Vector3d a_world(1.2 * std::sin(0.6 * tk), 0.9 * std::cos(0.4 * tk),
                                  0.5 * std::sin(1.1 * tk));
    const Eigen::Matrix3d R = s.T_world_body.rotationMatrix();
    t.states.push_back(s);
    t.gyro.push_back(w);
    t.accel.push_back(R.transpose() * (a_world - gravity));
    const Eigen::Vector3d p =
        s.T_world_body.translation() + s.velocity * dt + 0.5 * a_world * dt * dt;
    s.velocity += a_world * dt;
    s.T_world_body = core::Pose3(s.T_world_body.rotation() * core::expQuaternion(w * dt), p);
  }
  t.states.push_back(s);
  return t;
}

TEST(ImuGraphTest, RecoversBiasesAndVelocities) {
  const double dt = 0.005;
  const int per_window = 100;  // 0.5 s
  const int windows = 40;      // 20 s
  core::ImuPreintegrationOptions o;
  const Truth truth = simulate(per_window * windows, dt, o.gravity);
  core::ImuBias bias_true;
  bias_true.gyro = Eigen::Vector3d(0.02, -0.015, 0.01);
  bias_true.accel = Eigen::Vector3d(0.15, -0.1, 0.2);

  testing::Random rng(1401);
  const double sg = o.gyro_noise_density / std::sqrt(dt);
  const double sa = o.accel_noise_density / std::sqrt(dt);

  core::BackendOptions bo;
  bo.max_iterations = 50;
  auto backend = backend::createCeresBackend(bo);
  ASSERT_TRUE(backend.ok()) << backend.error();
  core::Backend& be = **backend;

  Eigen::VectorXd prior_sigmas(6);
  prior_sigmas << Eigen::Vector3d::Constant(0.01), Eigen::Vector3d::Constant(0.01);
  auto prior_noise = core::NoiseModel::fromSigmas(prior_sigmas);
  ASSERT_TRUE(prior_noise.ok());
  for (int w = 0; w <= windows; ++w) {
    const core::NavState& s = truth.states[static_cast<std::size_t>(w * per_window)];
    const auto pose = core::Variable::fromPose3(s.T_world_body);
    ASSERT_TRUE(be.addVariable(X(w), pose).ok());
    ASSERT_TRUE(be.addVariable(V(w), core::Variable::fromVector(Eigen::Vector3d::Zero())).ok());
    ASSERT_TRUE(be.addVariable(B(w), core::Variable::fromVector(Eigen::VectorXd::Zero(6))).ok());
    ASSERT_TRUE(be.addFactor(std::make_shared<core::PriorFactor>(X(w), pose, *prior_noise)).ok());
  }
  for (int w = 0; w < windows; ++w) {
    core::PreintegratedImu pim(o, core::ImuBias());  // integrated at zero bias
    for (int k = w * per_window; k < (w + 1) * per_window; ++k) {
      const auto i = static_cast<std::size_t>(k);
      const Eigen::Vector3d ng(rng.normal(sg), rng.normal(sg), rng.normal(sg));
      const Eigen::Vector3d na(rng.normal(sa), rng.normal(sa), rng.normal(sa));
      ASSERT_TRUE(pim.integrate(truth.gyro[i] + bias_true.gyro + ng,
                                truth.accel[i] + bias_true.accel + na, dt)
                      .ok());
    }
    auto imu = core::ImuFactor::create(X(w), V(w), B(w), X(w + 1), V(w + 1), pim);
    ASSERT_TRUE(imu.ok()) << imu.error();
    ASSERT_TRUE(be.addFactor(*imu).ok());
    auto walk = core::BiasRandomWalkFactor::create(B(w), B(w + 1), pim.deltaT(), o);
    ASSERT_TRUE(walk.ok()) << walk.error();
    ASSERT_TRUE(be.addFactor(*walk).ok());
  }

  const double chi2_before = be.chi2();
  const core::UpdateStats stats = be.optimizeBatch();
  EXPECT_TRUE(stats.converged) << stats.message;
  EXPECT_LT(be.chi2(), 1e-6 * chi2_before);
  // Consistency: the chi2 per residual dimension is about 1 at the optimum.
  const double dims = 6.0 * (windows + 1) + 15.0 * windows;
  EXPECT_LT(be.chi2() / dims, 2.0) << be.chi2();

  double worst_bg = 0.0, worst_ba = 0.0, worst_v = 0.0;
  for (int w = 0; w <= windows; ++w) {
    const auto b = be.estimate(B(w));
    const auto v = be.estimate(V(w));
    ASSERT_TRUE(b && v);
    const core::ImuBias est = core::ImuBias::fromArray(b->data());
    worst_bg = std::max(worst_bg, (est.gyro - bias_true.gyro).norm());
    worst_ba = std::max(worst_ba, (est.accel - bias_true.accel).norm());
    worst_v = std::max(
        worst_v,
        (v->value() - truth.states[static_cast<std::size_t>(w * per_window)].velocity).norm());
  }
  RecordProperty("worst_gyro_bias_error", std::to_string(worst_bg));
  RecordProperty("worst_accel_bias_error", std::to_string(worst_ba));
  // |b_g| = 0.027 rad/s and |b_a| = 0.27 m/s^2 to start with (the initial estimate is zero).
  EXPECT_LT(worst_bg, 1e-3) << "gyro bias error (rad/s)";
  EXPECT_LT(worst_ba, 0.02) << "accel bias error (m/s^2)";
  EXPECT_LT(worst_v, 0.02) << "velocity error (m/s)";
}

}  // namespace
}  // namespace omnimapper
