#include "omnimapper/core/graph/plane_factors.h"

#include <string>

#include "omnimapper/core/base/check.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/math/so3.h"
#include "pose_factor_math.h"

namespace omnimapper::core {

using detail::RowMat;

namespace {

const VariableType kPose = VariableType::pose3();
const VariableType kPlane = VariableType::plane3();

// Every Jacobian below uses the Plane3 retraction to first order:
// n (+) delta = n + B(n) delta[0..1] + O(|delta|^2), d (+) delta = d + delta[2]
// (variable.cpp, exponential map of S^2).
Eigen::Vector3d normalOf(const double* x) { return Eigen::Map<const Eigen::Vector3d>(x); }

}  // namespace

// ---- PosePlaneFactor --------------------------------------------------------

PosePlaneFactor::PosePlaneFactor(Key pose, Key plane, const Eigen::Vector4d& z_base,
                                 NoiseModel noise, RobustKernel kernel)
    : Factor({pose, plane}, {kPose, kPlane}, std::move(noise), kernel), z_(z_base) {
  checkResidualDim("PosePlaneFactor", residualDim() == 3, residualDim(), 3);
  const double norm = z_.head<3>().norm();
  OMNIMAPPER_CHECK(norm > 0.5 && norm < 2.0, "PosePlaneFactor: measurement normal not unit");
  z_ /= norm;
  B_ = planeTangentBasis(z_.head<3>());
}

// The plane in the base frame (Kaess, "Simultaneous localization and mapping
// with infinite planes", ICRA 2015, eq. 3 with our n . p + d = 0 sign):
// p_w = R p_b + t, so n_w . (R p_b + t) + d_w = 0 gives n_p = R^T n_w and
// d_p = d_w + n_w . t. Pose increment (R Exp(phi), t + R rho):
//   R'^T n_w = Exp(-phi) n_p ~ n_p + [n_p]x phi, d(d_p)/d rho = n_w^T R = n_p^T;
// plane increment: d(n_p)/d delta = R^T B_w, d(d_p)/d delta = [t^T B_w, 1].
bool PosePlaneFactor::evaluateError(const double* const* x, double* error,
                                    double* const* jacobians) const {
  const Pose3 T = Pose3::fromArray(x[0]);
  const Eigen::Matrix3d R = T.rotationMatrix();
  const Eigen::Vector3d& t = T.translation();
  const Eigen::Vector3d n_w = normalOf(x[1]);
  const double d_w = x[1][3];
  const Eigen::Vector3d n_p = R.transpose() * n_w;
  const double d_p = d_w + n_w.dot(t);
  Eigen::Map<Eigen::Vector3d> e(error);
  e.head<2>() = B_.transpose() * n_p;
  e(2) = d_p - z_(3);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat<3, 6>> J(jacobians[0]);
    J.setZero();
    J.block<2, 3>(0, 3) = B_.transpose() * hat(n_p);
    J.block<1, 3>(2, 0) = n_p.transpose();
  }
  if (jacobians[1] != nullptr) {
    const Eigen::Matrix<double, 3, 2> B_w = planeTangentBasis(n_w);
    Eigen::Map<RowMat<3, 3>> J(jacobians[1]);
    J.setZero();
    J.block<2, 2>(0, 0) = B_.transpose() * R.transpose() * B_w;
    J.block<1, 2>(2, 0) = t.transpose() * B_w;
    J(2, 2) = 1.0;
  }
  return true;
}

// ---- plane-plane virtual measurements ---------------------------------------

PlanePerpendicularFactor::PlanePerpendicularFactor(Key a, Key b, NoiseModel noise,
                                                   RobustKernel kernel)
    : Factor({a, b}, {kPlane, kPlane}, std::move(noise), kernel) {
  checkResidualDim("PlanePerpendicularFactor", residualDim() == 1, residualDim(), 1);
}

// e = n_a . n_b = cos(angle) = sin(90 deg - angle): the angle error to first order.
bool PlanePerpendicularFactor::evaluateError(const double* const* x, double* error,
                                             double* const* jacobians) const {
  const Eigen::Vector3d na = normalOf(x[0]), nb = normalOf(x[1]);
  error[0] = na.dot(nb);
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat<1, 3>> J(jacobians[0]);
    J << nb.transpose() * planeTangentBasis(na), 0.0;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat<1, 3>> J(jacobians[1]);
    J << na.transpose() * planeTangentBasis(nb), 0.0;
  }
  return true;
}

namespace {

// n_a x (s n_b) and its tangent Jacobians: d/d delta_a = -s [n_b]x B_a,
// d/d delta_b = s [n_a]x B_b (a x b = -[b]x a).
void parallelError(double s, const double* const* x, double* error, double* const* jacobians,
                   int rows) {
  const Eigen::Vector3d na = normalOf(x[0]), nb = normalOf(x[1]);
  Eigen::Map<Eigen::Vector3d>{error} = s * na.cross(nb);
  if (jacobians == nullptr) return;
  for (int k = 0; k < 2; ++k) {
    if (jacobians[k] == nullptr) continue;
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>> J(jacobians[k], rows, 3);
    J.setZero();
    if (k == 0) {
      J.topLeftCorner<3, 2>() = -s * hat(nb) * planeTangentBasis(na);
    } else {
      J.topLeftCorner<3, 2>() = s * hat(na) * planeTangentBasis(nb);
    }
  }
}

double checkedSign(double sign) {
  OMNIMAPPER_CHECK(sign == 1.0 || sign == -1.0, "plane factor sign must be +1 or -1, not {}", sign);
  return sign;
}

}  // namespace

SignedPlanePairFactor::SignedPlanePairFactor(const char* type_name, bool compares_offset, Key a,
                                             Key b, double sign, NoiseModel noise,
                                             RobustKernel kernel)
    : Factor({a, b}, {kPlane, kPlane}, std::move(noise), kernel),
      type_name_(type_name),
      compares_offset_(compares_offset),
      s_(checkedSign(sign)) {
  const int rows = compares_offset ? 4 : 3;
  // The full class name only on the failure path: constructing a factor stays allocation-free.
  if (residualDim() != rows) {
    checkResidualDim((std::string(type_name) + "Factor").c_str(), false, residualDim(), rows);
  }
}

// (n_a, d_a) and s (n_b, d_b) describe the same plane: the parallel error
// plus the offset difference (same orientation, so d compares directly).
bool SignedPlanePairFactor::evaluateError(const double* const* x, double* error,
                                          double* const* jacobians) const {
  const int rows = compares_offset_ ? 4 : 3;
  parallelError(s_, x, error, jacobians, rows);
  if (!compares_offset_) return true;
  error[3] = x[0][3] - s_ * x[1][3];
  if (jacobians != nullptr) {
    if (jacobians[0] != nullptr) jacobians[0][3 * 3 + 2] = 1.0;
    if (jacobians[1] != nullptr) jacobians[1][3 * 3 + 2] = -s_;
  }
  return true;
}

PlaneParallelFactor::PlaneParallelFactor(Key a, Key b, double sign, NoiseModel noise,
                                         RobustKernel kernel)
    : SignedPlanePairFactor("PlaneParallel", false, a, b, sign, std::move(noise), kernel) {}

PlaneCoplanarFactor::PlaneCoplanarFactor(Key a, Key b, double sign, NoiseModel noise,
                                         RobustKernel kernel)
    : SignedPlanePairFactor("PlaneCoplanar", true, a, b, sign, std::move(noise), kernel) {}

// ---- point on plane ---------------------------------------------------------

PointOnPlaneFactor::PointOnPlaneFactor(Key point, Key plane, NoiseModel noise, RobustKernel kernel)
    : Factor({point, plane}, {VariableType::point3(), kPlane}, std::move(noise), kernel) {
  checkResidualDim("PointOnPlaneFactor", residualDim() == 1, residualDim(), 1);
}

// e = n . p + d; de/dp = n^T, de/d delta = [p^T B(n), 1].
bool PointOnPlaneFactor::evaluateError(const double* const* x, double* error,
                                       double* const* jacobians) const {
  const Eigen::Vector3d p = Eigen::Map<const Eigen::Vector3d>(x[0]);
  const Eigen::Vector3d n = normalOf(x[1]);
  error[0] = n.dot(p) + x[1][3];
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) Eigen::Map<RowMat<1, 3>>{jacobians[0]} = n.transpose();
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat<1, 3>> J(jacobians[1]);
    J << p.transpose() * planeTangentBasis(n), 1.0;
  }
  return true;
}

}  // namespace omnimapper::core
