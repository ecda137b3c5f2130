// Private: the adapters between OmniMapper's core types and Ceres.
//
// Tangent-Jacobian "lifting": core factors return Jacobians on the tangent
// space of each variable. Ceres asks a CostFunction for Jacobians on the
// ambient parameters and multiplies them by the manifold's PlusJacobian. We
// report the ambient Jacobian as [J_tangent | 0] and declare PlusJacobian as
// [I; 0], so the product Ceres forms is exactly J_tangent. This keeps the
// analytic Jacobians intact and avoids the 7x6 quaternion chain rule in the
// hot loop. Every quantity Ceres derives (gradient, normal equations,
// covariance in the tangent space) only ever sees that product.
#pragma once

#include <ceres/ceres.h>

#include <memory>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::backend::internal {

/// A pose group (SE(2) as (x, y, theta), SE(3) as (t, q)) or a Plane3 with Plus =
/// core::retract (right-multiplied increment), Minus = core::localCoordinates
/// and the lifted Jacobians: PlusJacobian = [I; 0] (ambient x tangent),
/// MinusJacobian = [I | 0] (tangent x ambient). For SE(2) both are I3.
class LiftedPoseManifold final : public ceres::Manifold {
 public:
  explicit LiftedPoseManifold(core::VariableType type) : type_(type) {}
  int AmbientSize() const override { return type_.ambientDim(); }
  int TangentSize() const override { return type_.tangentDim(); }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool RightMultiplyByPlusJacobian(const double* x, int num_rows, const double* ambient_matrix,
                                   double* tangent_matrix) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

 private:
  core::VariableType type_;
};

/// The shared, stateless manifold for a variable type; nullptr for Euclidean types.
ceres::Manifold* manifoldFor(const core::VariableType& type);

/// Wraps a core factor; holds a shared reference so the factor outlives it.
class FactorCostFunction final : public ceres::CostFunction {
 public:
  explicit FactorCostFunction(core::FactorPtr factor);
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;
  const core::Factor& factor() const { return *factor_; }

 private:
  core::FactorPtr factor_;
  bool needs_lifting_ = false;  // some variable has ambient != tangent size
};

/// A ceres::LossFunction evaluating a core::RobustKernel.
class KernelLoss final : public ceres::LossFunction {
 public:
  explicit KernelLoss(const core::RobustKernel& kernel) : kernel_(kernel) {}
  void Evaluate(double sq_norm, double out[3]) const override;

 private:
  core::RobustKernel kernel_;
};

}  // namespace omnimapper::backend::internal
