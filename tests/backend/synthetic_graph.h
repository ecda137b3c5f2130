// Synthetic pose graphs with known ground truth for the backend tests, generated with a
// fixed seed: a robot driving `laps` laps of an outward spiral (2D) or of a rising helix
// with rolling and pitching attitude (3D), odometry i -> i+1 and loop closures
// i -> i + poses_per_lap (the same place one lap later). Every measurement is drawn so
// that the factor's error at the ground truth is exactly N(0, diag(sigma^2)) in the
// factor's own error coordinates (between_factor.h): z = Z_true * E^-1 with E built from
// the sampled error. The initial guess composes the noisy odometry from the true first pose.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/prior_factor.h"

namespace omnimapper::testing {

struct SyntheticEdge {
  std::size_t from = 0;  ///< from < to
  std::size_t to = 0;
  core::Variable measurement;  ///< the relative pose T_from^-1 T_to as measured
  core::FactorPtr factor;
  bool loop = false;
};

struct SyntheticGraph {
  int dimension = 2;
  std::vector<core::Variable> truth;           ///< pose of X(i)
  std::vector<core::Variable> odometry_guess;  ///< noisy odometry composed from truth[0]
  core::FactorPtr prior;                       ///< on X(0) at the truth, or null
  std::vector<SyntheticEdge> edges;

  std::size_t size() const { return truth.size(); }
  int tangentDim() const { return dimension == 2 ? 3 : 6; }
  std::vector<core::FactorPtr> factors() const {
    std::vector<core::FactorPtr> all;
    if (prior) all.push_back(prior);
    for (const auto& e : edges) all.push_back(e.factor);
    return all;
  }
  /// Residual dimensions minus free variable dimensions: the expectation of the chi2 at
  /// the optimum of a linear-Gaussian problem (the gauge counts as fixed when there is no
  /// prior, since the backend then holds one pose constant).
  int degreesOfFreedom() const {
    const int d = tangentDim();
    int residuals = prior ? d : 0;
    for (const auto& e : edges) residuals += e.factor->residualDim();
    const int free = static_cast<int>(size()) * d - (prior ? 0 : d);
    return residuals - free;
  }
};

struct SyntheticOptions {
  int dimension = 2;
  int laps = 4;
  int poses_per_lap = 40;
  double radius = 10.0;
  /// Sigmas of the factor error (2D: x, y, theta; 3D: t, then the quaternion vector part).
  Eigen::VectorXd odometry_sigmas;
  Eigen::VectorXd loop_sigmas;
  bool prior = true;
  double prior_sigma = 1e-3;
  std::uint64_t seed = 42;
  core::RobustKernel kernel;  ///< on every between factor
};

inline core::NoiseModel sigmasModel(const Eigen::VectorXd& sigmas) {
  auto noise = core::NoiseModel::fromSigmas(sigmas);
  EXPECT_TRUE(noise.ok()) << noise.error();
  return *noise;
}

/// a * b for two poses of the same type.
inline core::Variable compose(const core::Variable& a, const core::Variable& b) {
  if (a.type() == core::VariableType::pose2()) return core::Variable::fromPose2(a.pose2() * b.pose2());
  return core::Variable::fromPose3(a.pose3() * b.pose3());
}

/// a^-1 b for two poses of the same type.
inline core::Variable between(const core::Variable& a, const core::Variable& b) {
  if (a.type() == core::VariableType::pose2()) return core::Variable::fromPose2(a.pose2().between(b.pose2()));
  return core::Variable::fromPose3(a.pose3().between(b.pose3()));
}

/// The tangent vector d with retract(estimate, d) == truth (the covariance's coordinates).
inline Eigen::VectorXd tangentError(const core::Variable& estimate, const core::Variable& truth) {
  Eigen::VectorXd d(estimate.type().tangentDim());
  core::localCoordinates(estimate.type(), estimate.data(), truth.data(), d.data());
  return d;
}

inline core::FactorPtr makeBetween(int dimension, std::size_t i, std::size_t j, const core::Variable& z,
                                   const core::NoiseModel& noise, const core::RobustKernel& kernel) {
  if (dimension == 2) {
    return std::make_shared<core::BetweenPose2Factor>(core::X(i), core::X(j), z.pose2(), noise, kernel);
  }
  return std::make_shared<core::BetweenPose3Factor>(core::X(i), core::X(j), z.pose3(), noise, kernel);
}

/// A measurement of the true relative pose `z_true` whose factor error is `error`.
inline core::Variable perturbMeasurement(const core::Variable& z_true, const Eigen::VectorXd& error) {
  if (z_true.type() == core::VariableType::pose2()) {
    const core::Pose2 e(error[0], error[1], error[2]);
    return core::Variable::fromPose2(z_true.pose2() * e.inverse());
  }
  const Eigen::Vector3d v = error.tail<3>();
  const Eigen::Quaterniond q(std::sqrt(1.0 - v.squaredNorm()), v.x(), v.y(), v.z());
  const core::Pose3 e(q, Eigen::Vector3d(error.head<3>()));
  return core::Variable::fromPose3(z_true.pose3() * e.inverse());
}

inline core::Variable spiralPose(int dimension, std::size_t k, int per_lap, double radius) {
  const double a = 2.0 * M_PI * static_cast<double>(k) / per_lap;
  const double r = radius + 0.5 * static_cast<double>(k) / per_lap;
  if (dimension == 2) {
    return core::Variable::fromPose2(core::Pose2(r * std::cos(a), r * std::sin(a), a + M_PI / 2));
  }
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(a + M_PI / 2, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.1 * std::cos(2.0 * a), Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(0.1 * std::sin(3.0 * a), Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  return core::Variable::fromPose3(
      core::Pose3(R, Eigen::Vector3d(r * std::cos(a), r * std::sin(a), 0.8 * static_cast<double>(k) / per_lap)));
}

inline SyntheticGraph makeSpiralGraph(const SyntheticOptions& o) {
  SyntheticGraph g;
  g.dimension = o.dimension;
  const int d = g.tangentDim();
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  auto sample = [&](const Eigen::VectorXd& sigmas) {
    Eigen::VectorXd e(sigmas.size());
    for (Eigen::Index i = 0; i < e.size(); ++i) e[i] = sigmas[i] * unit(rng);
    return e;
  };
  const std::size_t n = static_cast<std::size_t>(o.laps * o.poses_per_lap);
  for (std::size_t k = 0; k < n; ++k) g.truth.push_back(spiralPose(o.dimension, k, o.poses_per_lap, o.radius));
  const core::NoiseModel odo_noise = sigmasModel(o.odometry_sigmas);
  const core::NoiseModel loop_noise = sigmasModel(o.loop_sigmas);
  auto addEdge = [&](std::size_t i, std::size_t j, bool loop) {
    SyntheticEdge e;
    e.from = i;
    e.to = j;
    e.loop = loop;
    e.measurement = perturbMeasurement(between(g.truth[i], g.truth[j]),
                                       sample(loop ? o.loop_sigmas : o.odometry_sigmas));
    e.factor = makeBetween(o.dimension, i, j, e.measurement, loop ? loop_noise : odo_noise, o.kernel);
    g.edges.push_back(std::move(e));
  };
  // Edges sorted by their later vertex, odometry first, as an incremental feed wants them.
  for (std::size_t k = 1; k < n; ++k) {
    addEdge(k - 1, k, false);
    if (k >= static_cast<std::size_t>(o.poses_per_lap)) addEdge(k - o.poses_per_lap, k, true);
  }
  if (o.prior) {
    g.prior = std::make_shared<core::PriorFactor>(
        core::X(0), g.truth[0], sigmasModel(Eigen::VectorXd::Constant(d, o.prior_sigma)));
  }
  g.odometry_guess.push_back(g.truth[0]);
  for (const auto& e : g.edges)
    if (!e.loop) g.odometry_guess.push_back(compose(g.odometry_guess.back(), e.measurement));
  return g;
}

/// Adds every variable (at `initial`) and factor of `g`; returns the factor ids in
/// g.factors() order.
inline std::vector<core::FactorId> loadGraph(core::Backend& backend, const SyntheticGraph& g,
                                             const std::vector<core::Variable>& initial) {
  for (std::size_t k = 0; k < g.size(); ++k) {
    const core::Status s = backend.addVariable(core::X(k), initial[k]);
    EXPECT_TRUE(s.ok()) << s.message();
  }
  std::vector<core::FactorId> ids;
  for (const auto& f : g.factors()) {
    auto id = backend.addFactor(f);
    EXPECT_TRUE(id.ok()) << id.error();
    if (id.ok()) ids.push_back(*id);
  }
  return ids;
}

/// Feeds `g` vertex by vertex (each with its edges to earlier vertices), initialising each
/// new vertex by composing its odometry edge onto the current estimate of the previous one,
/// and calls update() after each. Returns the chi2 after the last update.
inline double feedIncrementally(core::Backend& backend, const SyntheticGraph& g) {
  std::size_t next_edge = 0;
  for (std::size_t k = 0; k < g.size(); ++k) {
    core::Variable value = g.truth[0];
    if (k > 0) {
      const SyntheticEdge& odo = g.edges[next_edge];
      EXPECT_TRUE(odo.to == k && !odo.loop);
      value = compose(*backend.estimate(core::X(k - 1)), odo.measurement);
    }
    const core::Status s = backend.addVariable(core::X(k), value);
    EXPECT_TRUE(s.ok()) << s.message();
    if (k == 0 && g.prior) {
      EXPECT_TRUE(backend.addFactor(g.prior).ok());
    }
    for (; next_edge < g.edges.size() && g.edges[next_edge].to == k; ++next_edge) {
      auto id = backend.addFactor(g.edges[next_edge].factor);
      EXPECT_TRUE(id.ok()) << id.error();
    }
    backend.update();
  }
  return backend.chi2();
}

}  // namespace omnimapper::testing
