// Test helpers for omnimapper::core: seeded random poses/points/SPD matrices,
// central numeric differentiation on a variable's tangent space (through the
// shared core::retract), and a check of a Factor's analytic whitened
// Jacobians against it.
//
// Numeric Jacobians perturb delta on the tangent space of each variable,
// x_k (+) (+-h e_d), exactly as the optimiser does, so they check the
// contract of Factor::evaluate() (factor.h), not a particular parameterisation.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/math/so3.h"

namespace omnimapper::testing {

// ---- seeded random generation ---------------------------------------------

/// Seeded generator; every test builds its own so tests are independent.
class Random {
 public:
  explicit Random(unsigned seed = 42) : gen_(seed) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(gen_);
  }
  double normal(double sigma = 1.0) { return std::normal_distribution<double>(0.0, sigma)(gen_); }
  Eigen::VectorXd uniformVector(int n, double lo, double hi) {
    Eigen::VectorXd v(n);
    for (int i = 0; i < n; ++i) v[i] = uniform(lo, hi);
    return v;
  }
  Eigen::Vector2d vec2(double half_width = 1.0) {
    return uniformVector(2, -half_width, half_width);
  }
  Eigen::Vector3d vec3(double half_width = 1.0) {
    return uniformVector(3, -half_width, half_width);
  }
  /// A uniformly random direction times an angle uniform in [min_angle, max_angle].
  Eigen::Vector3d rotationVector(double min_angle, double max_angle) {
    Eigen::Vector3d axis;
    do {
      axis = vec3(1.0);
    } while (axis.norm() < 1e-3 || axis.norm() > 1.0);
    return axis.normalized() * uniform(min_angle, max_angle);
  }
  /// Rotation angle up to max_angle (radians), translation in a cube of half-width `t`.
  core::Pose3 pose3(double t = 5.0, double max_angle = M_PI - 0.05) {
    return core::Pose3(core::expQuaternion(rotationVector(0.0, max_angle)), vec3(t));
  }
  core::Pose2 pose2(double t = 5.0, double max_angle = M_PI - 0.05) {
    return core::Pose2(vec2(t), uniform(-max_angle, max_angle));
  }
  /// vec2() / vec3() and pose2() / pose3() chosen by dimension or type, for
  /// checks written once for 2D and 3D (same draws as the named ones).
  template <int D>
  Eigen::Matrix<double, D, 1> vec(double half_width = 1.0) {
    return uniformVector(D, -half_width, half_width);
  }
  template <typename Pose>
  Pose pose(double t = 5.0, double max_angle = M_PI - 0.05) {
    if constexpr (std::is_same_v<Pose, core::Pose2>) {
      return pose2(t, max_angle);
    } else {
      return pose3(t, max_angle);
    }
  }
  /// A random symmetric positive definite matrix with off-diagonal coupling,
  /// eigenvalues roughly in [lo, hi].
  Eigen::MatrixXd spd(int n, double lo = 0.5, double hi = 50.0) {
    // Random orthonormal basis from the QR of a Gaussian matrix.
    Eigen::MatrixXd g(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) g(i, j) = normal();
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    const Eigen::MatrixXd q = qr.householderQ();
    Eigen::VectorXd eig(n);
    for (int i = 0; i < n; ++i) eig[i] = std::exp(uniform(std::log(lo), std::log(hi)));
    Eigen::MatrixXd m = q * eig.asDiagonal() * q.transpose();
    return 0.5 * (m + m.transpose());  // exactly symmetric
  }
  std::mt19937& engine() { return gen_; }

 private:
  std::mt19937 gen_;
};

// ---- numeric differentiation ----------------------------------------------

/// Central difference of f at 0 w.r.t. a `dim`-vector: column d is
/// (f(h e_d) - f(-h e_d)) / 2h.
inline Eigen::MatrixXd numericDerivative(
    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f, int dim, double h = 1e-6) {
  Eigen::MatrixXd J;
  for (int d = 0; d < dim; ++d) {
    Eigen::VectorXd delta = Eigen::VectorXd::Zero(dim);
    delta[d] = h;
    const Eigen::VectorXd fp = f(delta);
    const Eigen::VectorXd fm = f(-delta);
    if (d == 0) J.resize(fp.size(), dim);
    J.col(d) = (fp - fm) / (2.0 * h);
  }
  return J;
}

/// The value of x (+) delta through core::retract.
inline core::Variable retracted(const core::Variable& x, const Eigen::VectorXd& delta) {
  Eigen::VectorXd out(x.value().size());
  core::retract(x.type(), x.data(), delta.data(), out.data());
  return core::Variable(x.type(), out);
}

/// The tangent vector delta with x0 (+) delta = x, through core::localCoordinates
/// (the inverse of retracted()).
inline Eigen::VectorXd localCoordinatesOf(const core::Variable& x0, const core::Variable& x) {
  Eigen::VectorXd d(x0.type().tangentDim());
  core::localCoordinates(x0.type(), x0.data(), x.data(), d.data());
  return d;
}

/// Whitened residual and analytic Jacobians from Factor::evaluate().
struct Evaluation {
  bool ok = false;
  Eigen::VectorXd residual;
  std::vector<Eigen::MatrixXd> jacobians;  // residualDim x tangentDim(k)
};

inline Evaluation evaluateFactor(const core::Factor& factor, const std::vector<core::Variable>& x,
                                 bool with_jacobians = true) {
  using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int m = factor.residualDim();
  std::vector<const double*> params;
  for (const auto& v : x) params.push_back(v.data());
  std::vector<RowMajor> jac;
  std::vector<double*> jac_ptrs;
  for (const auto& v : x) {
    // Filled with NaN so that an entry the factor forgets to write is caught.
    jac.emplace_back(
        RowMajor::Constant(m, v.type().tangentDim(), std::numeric_limits<double>::quiet_NaN()));
  }
  for (auto& j : jac) jac_ptrs.push_back(j.data());
  Evaluation out;
  out.residual = Eigen::VectorXd::Constant(m, std::numeric_limits<double>::quiet_NaN());
  out.ok = factor.evaluate(params.data(), out.residual.data(),
                           with_jacobians ? jac_ptrs.data() : nullptr);
  if (with_jacobians) {
    for (const auto& j : jac) out.jacobians.emplace_back(j);
  }
  return out;
}

/// Numeric whitened Jacobians of the factor w.r.t. each variable's tangent space.
inline std::vector<Eigen::MatrixXd> numericJacobians(const core::Factor& factor,
                                                     const std::vector<core::Variable>& x,
                                                     double h = 1e-6) {
  std::vector<Eigen::MatrixXd> out;
  for (std::size_t k = 0; k < x.size(); ++k) {
    auto f = [&](const Eigen::VectorXd& delta) {
      std::vector<core::Variable> xp = x;
      xp[k] = retracted(x[k], delta);
      return evaluateFactor(factor, xp, false).residual;
    };
    out.push_back(numericDerivative(f, x[k].type().tangentDim(), h));
  }
  return out;
}

inline double maxAbs(const Eigen::MatrixXd& m) {
  return m.size() == 0 ? 0.0 : m.cwiseAbs().maxCoeff();
}

/// Analytic vs numeric Jacobians: every entry within tol * max(1, max|J_k|).
/// Also checks that the residual without Jacobians is the same and finite.
inline ::testing::AssertionResult jacobiansMatchNumeric(const core::Factor& factor,
                                                        const std::vector<core::Variable>& x,
                                                        double tol = 1e-6, double h = 1e-6) {
  const Evaluation a = evaluateFactor(factor, x, true);
  if (!a.ok) return ::testing::AssertionFailure() << factor.typeName() << ": evaluate() failed";
  if (!a.residual.allFinite())
    return ::testing::AssertionFailure()
           << factor.typeName() << ": non-finite residual " << a.residual.transpose();
  const Evaluation r = evaluateFactor(factor, x, false);
  if (!r.ok || (r.residual - a.residual).cwiseAbs().maxCoeff() > 1e-12)
    return ::testing::AssertionFailure()
           << factor.typeName() << ": residual depends on whether Jacobians are requested";
  const auto numeric = numericJacobians(factor, x, h);
  for (std::size_t k = 0; k < x.size(); ++k) {
    if (!a.jacobians[k].allFinite())
      return ::testing::AssertionFailure()
             << factor.typeName() << ": Jacobian " << k << " has unwritten/non-finite entries\n"
             << a.jacobians[k];
    const double scale = std::max(1.0, maxAbs(numeric[k]));
    const double err = maxAbs(a.jacobians[k] - numeric[k]);
    if (!(err <= tol * scale)) {
      std::ostringstream os;
      os << factor.typeName() << ": Jacobian " << k << " (" << x[k].type().name()
         << ") differs from numeric by " << err << " (scale " << scale << ")\nanalytic:\n"
         << a.jacobians[k] << "\nnumeric:\n"
         << numeric[k];
      return ::testing::AssertionFailure() << os.str();
    }
  }
  return ::testing::AssertionSuccess();
}

}  // namespace omnimapper::testing
