// ImuFactor and BiasRandomWalkFactor (imu_factor.h): analytic Jacobians on
// every variable against numeric differentiation through core::retract (with
// and without an IMU-body extrinsic, bias away from the linearisation point),
// zero error at the preintegrated prediction, the error's response to known
// perturbations, the noise model, and construction errors.
#include "omnimapper/core/graph/imu_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "imu_test_util.h"
#include "numeric_jacobian.h"
#include "omnimapper/core/graph/high_level_graph.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::core {
namespace {

using testing::jacobiansMatchNumeric;
using testing::preintegrate;
using testing::Random;
using testing::randomBias;
using testing::smoothImuSequence;

std::vector<Variable> variables(const NavState& i, const ImuBias& b, const NavState& j) {
  return {Variable::fromPose3(i.T_world_body), Variable::fromVector(i.velocity),
          Variable::fromVector(b.vector()), Variable::fromPose3(j.T_world_body),
          Variable::fromVector(j.velocity)};
}

NavState randomState(Random& rng) {
  NavState s;
  s.T_world_body = rng.pose3(5.0, 3.0);
  s.velocity = rng.vec3(2.0);
  return s;
}

/// A perturbed state j near the prediction (residual of moderate size, rotations up to ~0.3 rad).
NavState nearPrediction(Random& rng, const PreintegratedImu& pim, const NavState& i,
                        const ImuBias& b) {
  NavState j = pim.predict(i, b);
  j.T_world_body = j.T_world_body * Pose3(expQuaternion(rng.vec3(0.2)), rng.vec3(0.3));
  j.velocity += rng.vec3(0.3);
  return j;
}

TEST(ImuFactorTest, JacobiansMatchNumeric) {
  Random rng(1301);
  for (int trial = 0; trial < 100; ++trial) {
    ImuPreintegrationOptions o;
    if (trial % 2 == 1) o.T_body_imu = rng.pose3(0.5, 2.0);
    if (trial % 3 == 0) o.gravity = rng.vec3(10.0);
    const ImuBias bias_hat = randomBias(rng, 0.05, 0.3);
    const PreintegratedImu pim =
        preintegrate(smoothImuSequence(rng, 40 + trial, 0.005), o, bias_hat);
    // The bias estimate away from bias_hat exercises the correction's Jacobian.
    ImuBias b = bias_hat;
    b.gyro += rng.vec3(0.05);
    b.accel += rng.vec3(0.3);
    const NavState si = randomState(rng);
    const NavState sj = nearPrediction(rng, pim, si, b);
    auto noise = NoiseModel::fromInformation(rng.spd(9, 0.5, 50.0));
    ASSERT_TRUE(noise.ok()) << noise.error();
    const ImuFactor f(X(0), V(0), B(0), X(1), V(1), pim, *noise);
    EXPECT_TRUE(jacobiansMatchNumeric(f, variables(si, b, sj), 1e-6));

    // With the preintegrated covariance (large whitened entries): same check, relative.
    auto g = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), pim);
    ASSERT_TRUE(g.ok()) << g.error();
    EXPECT_TRUE(jacobiansMatchNumeric(**g, variables(si, b, sj), 1e-6));
  }
}

TEST(ImuFactorTest, ZeroErrorAtPrediction) {
  Random rng(1302);
  for (int trial = 0; trial < 50; ++trial) {
    ImuPreintegrationOptions o;
    o.T_body_imu = rng.pose3(0.3, 1.0);
    const ImuBias bias_hat = randomBias(rng, 0.02, 0.2);
    const PreintegratedImu pim = preintegrate(smoothImuSequence(rng, 100, 0.005), o, bias_hat);
    const ImuBias b = trial % 2 == 0 ? bias_hat : randomBias(rng, 0.02, 0.2);
    const NavState si = randomState(rng);
    const NavState sj = pim.predict(si, b);
    auto f = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), pim);
    ASSERT_TRUE(f.ok()) << f.error();
    EXPECT_LT((*f)->error(si.T_world_body, si.velocity, b, sj.T_world_body, sj.velocity).norm(),
              1e-10);
    // Through the Factor interface too (whitened by a covariance of ~1e-8).
    Values values;
    const std::vector<Variable> xs = variables(si, b, sj);
    const std::vector<Key> keys = {X(0), V(0), B(0), X(1), V(1)};
    for (std::size_t k = 0; k < keys.size(); ++k) values.insert(keys[k], xs[k]);
    EXPECT_LT((*f)->chi2(values), 1e-8);
  }
}

// Known perturbations of state j, identity extrinsic: e_v = R_i^T dv_j, e_p = R_i^T dp_j,
// e_R = Log(R_i^T R_j') w.r.t. the prediction's rotation.
TEST(ImuFactorTest, ErrorRespondsToPerturbations) {
  Random rng(1303);
  ImuPreintegrationOptions o;
  const PreintegratedImu pim = preintegrate(smoothImuSequence(rng, 100, 0.005), o, ImuBias());
  const ImuFactor f(X(0), V(0), B(0), X(1), V(1), pim, NoiseModel::unit(9));
  const NavState si = randomState(rng);
  const NavState sj = pim.predict(si, ImuBias());
  const Eigen::Matrix3d RiT = si.T_world_body.rotationMatrix().transpose();
  const Eigen::Vector3d dv = rng.vec3(0.5), dp = rng.vec3(0.5), dphi = rng.vec3(0.3);

  NavState v = sj;
  v.velocity += dv;
  Vector9d e = f.error(si.T_world_body, si.velocity, ImuBias(), v.T_world_body, v.velocity);
  EXPECT_LT((e.segment<3>(3) - RiT * dv).norm(), 1e-10);
  EXPECT_LT(e.head<3>().norm() + e.tail<3>().norm(), 1e-10);

  NavState p = sj;
  p.T_world_body = Pose3(sj.T_world_body.rotation(), sj.T_world_body.translation() + dp);
  e = f.error(si.T_world_body, si.velocity, ImuBias(), p.T_world_body, p.velocity);
  EXPECT_LT((e.tail<3>() - RiT * dp).norm(), 1e-10);
  EXPECT_LT(e.head<6>().norm(), 1e-10);

  NavState r = sj;
  r.T_world_body =
      Pose3(sj.T_world_body.rotation() * expQuaternion(dphi), sj.T_world_body.translation());
  e = f.error(si.T_world_body, si.velocity, ImuBias(), r.T_world_body, r.velocity);
  EXPECT_LT((e.head<3>() - dphi).norm(), 1e-10);
  EXPECT_LT(e.tail<6>().norm(), 1e-10);

  // A velocity error at i shows up as -R_i^T dv in e_v and -R_i^T dv dt in e_p.
  e = f.error(si.T_world_body, si.velocity + dv, ImuBias(), sj.T_world_body, sj.velocity);
  EXPECT_LT((e.segment<3>(3) + RiT * dv).norm(), 1e-10);
  EXPECT_LT((e.tail<3>() + RiT * dv * pim.deltaT()).norm(), 1e-10);
}

TEST(ImuFactorTest, NoiseModelIsThePreintegratedCovariance) {
  Random rng(1304);
  const PreintegratedImu pim =
      preintegrate(smoothImuSequence(rng, 100, 0.005), ImuPreintegrationOptions(), ImuBias());
  auto f = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), pim);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_EQ((*f)->residualDim(), 9);
  EXPECT_EQ((*f)->typeName(), "ImuPreintegrated");
  const Eigen::MatrixXd cov = (*f)->noiseModel().covariance();
  EXPECT_LT((cov - pim.covariance()).norm(), 1e-9 * pim.covariance().norm());
  const std::vector<Key> keys = {X(0), V(0), B(0), X(1), V(1)};
  EXPECT_EQ((*f)->keys(), keys);
  EXPECT_EQ((*f)->variableTypes()[2], VariableType::vector(6));
}

TEST(ImuFactorTest, CreateRejectsEmptyOrInvalid) {
  auto empty = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), PreintegratedImu());
  EXPECT_FALSE(empty.ok());
  EXPECT_NE(empty.error().find("no IMU sample"), std::string::npos) << empty.error();
  ImuPreintegrationOptions bad;
  bad.gyro_noise_density = -1.0;
  PreintegratedImu pim(bad);
  ASSERT_TRUE(pim.integrate(Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 9.81), 0.005).ok());
  auto invalid = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), pim);
  EXPECT_FALSE(invalid.ok());
  EXPECT_NE(invalid.error().find("gyro_noise_density"), std::string::npos) << invalid.error();
}

TEST(BiasRandomWalkFactorTest, ResidualNoiseAndJacobians) {
  Random rng(1305);
  ImuPreintegrationOptions o;
  const double dt = 0.5;
  auto f = BiasRandomWalkFactor::create(B(0), B(1), dt, o);
  ASSERT_TRUE(f.ok()) << f.error();
  EXPECT_EQ((*f)->typeName(), "BiasRandomWalk");
  EXPECT_EQ((*f)->residualDim(), 6);
  const Eigen::MatrixXd cov = (*f)->noiseModel().covariance();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(cov(k, k), o.gyro_random_walk * o.gyro_random_walk * dt, 1e-20);
    EXPECT_NEAR(cov(k + 3, k + 3), o.accel_random_walk * o.accel_random_walk * dt, 1e-16);
  }
  for (int trial = 0; trial < 20; ++trial) {
    const Vector6d bi = randomBias(rng, 0.05, 0.3).vector(),
                   bj = randomBias(rng, 0.05, 0.3).vector();
    const std::vector<Variable> xs = {Variable::fromVector(bi), Variable::fromVector(bj)};
    Eigen::VectorXd expected = bj - bi;
    (*f)->noiseModel().whitenInPlace(expected.data());
    const auto ev = testing::evaluateFactor(**f, xs, false);
    ASSERT_TRUE(ev.ok);
    EXPECT_LT((ev.residual - expected).norm(), 1e-9 * expected.norm());
    EXPECT_TRUE(jacobiansMatchNumeric(**f, xs, 1e-6));
  }
  EXPECT_FALSE(BiasRandomWalkFactor::create(B(0), B(1), 0.0, o).ok());
  EXPECT_FALSE(BiasRandomWalkFactor::create(B(0), B(1), std::nan(""), o).ok());
  o.accel_random_walk = 0.0;
  EXPECT_FALSE(BiasRandomWalkFactor::create(B(0), B(1), dt, o).ok());
}

// The high-level graph (JSON and DOT export) takes both factors like any other.
TEST(ImuFactorTest, HighLevelGraphExport) {
  Random rng(1306);
  ImuPreintegrationOptions o;
  const PreintegratedImu pim = preintegrate(smoothImuSequence(rng, 100, 0.005), o, ImuBias());
  auto imu = ImuFactor::create(X(0), V(0), B(0), X(1), V(1), pim);
  auto walk = BiasRandomWalkFactor::create(B(0), B(1), pim.deltaT(), o);
  ASSERT_TRUE(imu.ok() && walk.ok());
  HighLevelGraph g;
  const NavState s0 = randomState(rng), s1 = pim.predict(s0, ImuBias());
  const std::vector<std::pair<Key, Variable>> vars = {
      {X(0), Variable::fromPose3(s0.T_world_body)},
      {V(0), Variable::fromVector(s0.velocity)},
      {B(0), Variable::fromVector(Vector6d::Zero())},
      {X(1), Variable::fromPose3(s1.T_world_body)},
      {V(1), Variable::fromVector(s1.velocity)},
      {B(1), Variable::fromVector(Vector6d::Zero())}};
  for (const auto& [k, v] : vars) g.addVertex({k, v.type(), v, true, std::nullopt});
  FactorMetadata m;
  m.plugin = "imu";
  g.addEdge(makeGraphEdge(1, **imu, m, TimeRange()));
  g.addEdge(makeGraphEdge(2, **walk, m, TimeRange()));
  const std::string json = g.toJson();
  EXPECT_NE(json.find("\"ImuPreintegrated\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"BiasRandomWalk\""), std::string::npos);
  EXPECT_NE(g.toDot().find("ImuPreintegrated"), std::string::npos);
}

}  // namespace
}  // namespace omnimapper::core
