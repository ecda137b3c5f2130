// Plane3 landmarks through the Ceres backend (the lifted S^2 x R manifold of
// ceres_adapters.h): a drifting trajectory observing four room planes is
// corrected, the planes are recovered from perturbed initial values, their
// marginal covariance is 3x3 (tangent), and a perpendicularity virtual
// measurement pulls two noisily measured walls to 90 degrees.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "make_backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/plane_factors.h"
#include "omnimapper/core/graph/prior_factor.h"

namespace omnimapper {
namespace {

using core::Key;
using core::Pose3;
using core::Variable;
constexpr double kDeg = M_PI / 180.0;

Eigen::Vector4d planeInBase(const Pose3& T_wb, const Eigen::Vector4d& w) {
  const Eigen::Vector3d n = T_wb.rotationMatrix().transpose() * w.head<3>();
  return {n.x(), n.y(), n.z(), w(3) + w.head<3>().dot(T_wb.translation())};
}

double normalAngle(const Eigen::Vector4d& a, const Eigen::Vector4d& b) {
  return std::acos(std::clamp(a.head<3>().normalized().dot(b.head<3>().normalized()), -1.0, 1.0));
}

Variable perturbedPlane(const Eigen::Vector4d& p, double angle, double offset) {
  const Eigen::Vector3d axis = p.head<3>().unitOrthogonal();
  const Eigen::Vector3d n = Eigen::AngleAxisd(angle, axis) * p.head<3>();
  return Variable::fromPlane3(n, p(3) + offset);
}

TEST(PlaneGraph, PlanesCorrectADriftingTrajectoryAndAreRecovered) {
  // A floor and three walls (normals into the room).
  const std::vector<Eigen::Vector4d> planes = {
      {0, 0, 1, 0}, {-1, 0, 0, 3}, {0, -1, 0, 2.5}, {0, 1, 0, 2.0}};
  std::vector<Pose3> truth;
  for (int i = 0; i < 8; ++i) {
    truth.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.15 * i, Eigen::Vector3d::UnitZ())),
                       Eigen::Vector3d(0.3 * i, 0.1 * i, 1.2));
  }
  auto backend = testing::makeBackend(core::BackendOptions());
  ASSERT_NE(backend, nullptr);
  // Odometry with a constant bias (drift, > 0.1 m at the end), weak; an exact
  // prior on the first pose.
  const Pose3 bias(Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(0.02, -0.01, 0.01));
  Pose3 dead_reckoning = truth[0];
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) dead_reckoning = dead_reckoning * (truth[i - 1].between(truth[i]) * bias);
    ASSERT_TRUE(backend->addVariable(core::X(i), Variable::fromPose3(dead_reckoning)).ok());
  }
  ASSERT_TRUE(
      backend
          ->addFactor(std::make_shared<core::PriorFactor>(core::X(0), Variable::fromPose3(truth[0]),
                                                          *core::NoiseModel::isotropic(6, 1e-4)))
          .ok());
  for (std::size_t i = 1; i < truth.size(); ++i) {
    ASSERT_TRUE(backend
                    ->addFactor(std::make_shared<core::BetweenPose3Factor>(
                        core::X(i - 1), core::X(i), truth[i - 1].between(truth[i]) * bias,
                        *core::NoiseModel::isotropic(6, 0.05)))
                    .ok());
  }
  // Planes: initial values 3 deg / 5 cm off; exact measurements from every pose (1 deg / 1 cm).
  const auto plane_noise = *core::NoiseModel::fromSigmas(Eigen::Vector3d(1 * kDeg, 1 * kDeg, 0.01));
  for (std::size_t j = 0; j < planes.size(); ++j) {
    ASSERT_TRUE(backend->addVariable(Key('p', j), perturbedPlane(planes[j], 3 * kDeg, 0.05)).ok());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      ASSERT_TRUE(backend
                      ->addFactor(std::make_shared<core::PosePlaneFactor>(
                          core::X(i), Key('p', j), planeInBase(truth[i], planes[j]), plane_noise))
                      .ok());
    }
  }
  const double drift = (dead_reckoning.translation() - truth.back().translation()).norm();
  ASSERT_GT(drift, 0.1);
  backend->optimizeBatch();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const Pose3 est = backend->estimate(core::X(i))->pose3();
    // The biased odometry still pulls (it is weighted, not wrong by design),
    // so the optimum is close to, not at, the truth: > 20x better than the drift.
    EXPECT_LT((est.translation() - truth[i].translation()).norm(), 0.005) << "pose " << i;
  }
  for (std::size_t j = 0; j < planes.size(); ++j) {
    const Variable v = *backend->estimate(Key('p', j));
    EXPECT_TRUE(v.isValid());
    EXPECT_LT(normalAngle(v.plane3(), planes[j]), 0.1 * kDeg) << "plane " << j;  // from 3 deg
    EXPECT_NEAR(v.plane3()(3), planes[j](3), 0.002) << "plane " << j;            // from 5 cm
  }
  auto cov = backend->marginalCovariance(Key('p', 1));
  ASSERT_TRUE(cov.ok()) << cov.error();
  EXPECT_EQ(cov->rows(), 3);
  EXPECT_EQ(cov->cols(), 3);
  EXPECT_GT(cov->diagonal().minCoeff(), 0.0);
}

// The sliding mode with plane landmarks: old poses leave the active window
// while the planes stay in it (they are re-observed), and the map converges.
// (fixed_lag marginalises variables by age, landmarks included, so a plane
// re-observed after `lag` newer variables is refused: docs/plugins/plane_landmarks.md.)
TEST(PlaneGraph, SlidingModeKeepsThePlanes) {
  const std::vector<Eigen::Vector4d> planes = {{0, 0, 1, 0}, {-1, 0, 0, 3}, {0, -1, 0, 2.5}};
  for (core::BackendMode mode : {core::BackendMode::kSliding}) {
    core::BackendOptions o;
    o.mode = mode;
    o.window_size = 4;
    o.lag = 4;
    auto backend = testing::makeBackend(o);
    ASSERT_NE(backend, nullptr);
    const auto plane_noise =
        *core::NoiseModel::fromSigmas(Eigen::Vector3d(1 * kDeg, 1 * kDeg, 0.01));
    for (std::size_t j = 0; j < planes.size(); ++j) {
      ASSERT_TRUE(
          backend->addVariable(Key('p', j), perturbedPlane(planes[j], 2 * kDeg, 0.03)).ok());
    }
    std::vector<Pose3> truth;
    std::size_t marginalised = 0;
    for (int i = 0; i < 12; ++i) {
      truth.emplace_back(Eigen::Quaterniond(Eigen::AngleAxisd(0.05 * i, Eigen::Vector3d::UnitZ())),
                         Eigen::Vector3d(0.1 * i, 0.05 * i, 1.0));
      const Pose3 guess = i == 0 ? truth[0] : backend->estimate(core::X(i - 1))->pose3() *
                                                  truth[i - 1].between(truth[i]);
      ASSERT_TRUE(backend->addVariable(core::X(i), Variable::fromPose3(guess)).ok());
      if (i == 0) {
        ASSERT_TRUE(backend
                        ->addFactor(std::make_shared<core::PriorFactor>(
                            core::X(0), Variable::fromPose3(truth[0]),
                            *core::NoiseModel::isotropic(6, 1e-4)))
                        .ok());
      } else {
        ASSERT_TRUE(backend
                        ->addFactor(std::make_shared<core::BetweenPose3Factor>(
                            core::X(i - 1), core::X(i), truth[i - 1].between(truth[i]),
                            *core::NoiseModel::isotropic(6, 0.01)))
                        .ok());
      }
      for (std::size_t j = 0; j < planes.size(); ++j) {
        const auto added = backend->addFactor(std::make_shared<core::PosePlaneFactor>(
            core::X(i), Key('p', j), planeInBase(truth[i], planes[j]), plane_noise));
        ASSERT_TRUE(added.ok()) << static_cast<int>(mode) << " pose " << i << ": " << added.error();
      }
      marginalised += backend->update().marginalized_variables;
    }
    EXPECT_EQ(marginalised, 0u);
    for (std::size_t j = 0; j < planes.size(); ++j) {
      const auto v = backend->estimate(Key('p', j));
      ASSERT_TRUE(v.has_value());
      EXPECT_TRUE(v->isValid());
      EXPECT_LT(normalAngle(v->plane3(), planes[j]), 0.05 * kDeg) << "plane " << j;
      EXPECT_NEAR(v->plane3()(3), planes[j](3), 0.002) << "plane " << j;
    }
    const Pose3 last = backend->estimate(core::X(11))->pose3();
    EXPECT_LT((last.translation() - truth.back().translation()).norm(), 0.002);
  }
}

TEST(PlaneGraph, PerpendicularityPullsTwoNoisyWallsToNinetyDegrees) {
  // Two walls at exactly 90 deg, each measured once from a fixed pose with
  // its normal 2 deg off (in opposite directions): 86 deg apart as measured.
  const Pose3 T;
  const Eigen::Vector4d a(1, 0, 0, 2), b(0, 1, 0, 2);
  const Eigen::Vector4d za = perturbedPlane(a, 2 * kDeg, 0.0).plane3();
  const Eigen::Vector3d nb = Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d::UnitZ()) * b.head<3>();
  const Eigen::Vector4d zb(nb.x(), nb.y(), nb.z(), 2);
  for (bool with_relation : {false, true}) {
    auto backend = testing::makeBackend(core::BackendOptions());
    ASSERT_NE(backend, nullptr);
    ASSERT_TRUE(backend->addVariable(core::X(0), Variable::fromPose3(T)).ok());
    ASSERT_TRUE(backend
                    ->addFactor(std::make_shared<core::PriorFactor>(
                        core::X(0), Variable::fromPose3(T), *core::NoiseModel::isotropic(6, 1e-6)))
                    .ok());
    const auto noise = *core::NoiseModel::fromSigmas(Eigen::Vector3d(1 * kDeg, 1 * kDeg, 0.01));
    ASSERT_TRUE(backend->addVariable(Key('p', 0), Variable::fromPlane3(za.head<3>(), za(3))).ok());
    ASSERT_TRUE(backend->addVariable(Key('p', 1), Variable::fromPlane3(zb.head<3>(), zb(3))).ok());
    ASSERT_TRUE(
        backend
            ->addFactor(std::make_shared<core::PosePlaneFactor>(core::X(0), Key('p', 0), za, noise))
            .ok());
    ASSERT_TRUE(
        backend
            ->addFactor(std::make_shared<core::PosePlaneFactor>(core::X(0), Key('p', 1), zb, noise))
            .ok());
    if (with_relation) {
      ASSERT_TRUE(backend
                      ->addFactor(std::make_shared<core::PlanePerpendicularFactor>(
                          Key('p', 0), Key('p', 1), *core::NoiseModel::isotropic(1, 0.05 * kDeg),
                          *core::RobustKernel::create(core::RobustKernel::Type::kCauchy, 1.0)))
                      .ok());
    }
    backend->optimizeBatch();
    const double angle = normalAngle(backend->estimate(Key('p', 0))->plane3(),
                                     backend->estimate(Key('p', 1))->plane3());
    if (with_relation) {
      EXPECT_NEAR(angle, 90 * kDeg, 0.2 * kDeg);
    } else {
      EXPECT_GT(std::abs(angle - 90 * kDeg), 1.0 * kDeg);  // as measured
    }
  }
}

}  // namespace
}  // namespace omnimapper
