#include "ceres_adapters.h"

#include <cstring>
#include <vector>

namespace omnimapper::backend::internal {

bool LiftedPoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  core::retract(type_, x, delta, x_plus_delta);
  return true;
}

bool LiftedPoseManifold::PlusJacobian(const double* /*x*/, double* jacobian) const {
  // Row-major ambient x tangent [I; 0].
  const int a = AmbientSize(), t = TangentSize();
  std::memset(jacobian, 0, sizeof(double) * static_cast<std::size_t>(a * t));
  for (int i = 0; i < t; ++i) jacobian[i * t + i] = 1.0;
  return true;
}

bool LiftedPoseManifold::RightMultiplyByPlusJacobian(const double* /*x*/, int num_rows,
                                                     const double* ambient_matrix,
                                                     double* tangent_matrix) const {
  // (rows x ambient) * [I; 0] keeps the first `tangent` columns of each row.
  const int a = AmbientSize(), t = TangentSize();
  for (int r = 0; r < num_rows; ++r) {
    std::memcpy(tangent_matrix + t * r, ambient_matrix + a * r,
                sizeof(double) * static_cast<std::size_t>(t));
  }
  return true;
}

bool LiftedPoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  core::localCoordinates(type_, x, y, y_minus_x);
  return true;
}

bool LiftedPoseManifold::MinusJacobian(const double* /*x*/, double* jacobian) const {
  // Row-major tangent x ambient [I | 0].
  const int a = AmbientSize(), t = TangentSize();
  std::memset(jacobian, 0, sizeof(double) * static_cast<std::size_t>(a * t));
  for (int i = 0; i < t; ++i) jacobian[i * a + i] = 1.0;
  return true;
}

ceres::Manifold* manifoldFor(const core::VariableType& type) {
  static LiftedPoseManifold pose2(core::VariableType::pose2());
  static LiftedPoseManifold pose3(core::VariableType::pose3());
  // A Plane3 (S^2 x R, ambient 4, tangent 3) is lifted the same way: its
  // factors return tangent Jacobians and Plus is core::retract.
  static LiftedPoseManifold plane3(core::VariableType::plane3());
  switch (type.kind) {
    case core::VariableKind::kPose2:
      return &pose2;
    case core::VariableKind::kPose3:
      return &pose3;
    case core::VariableKind::kPlane3:
      return &plane3;
    default:
      return nullptr;
  }
}

FactorCostFunction::FactorCostFunction(core::FactorPtr factor) : factor_(std::move(factor)) {
  set_num_residuals(factor_->residualDim());
  for (const auto& type : factor_->variableTypes()) {
    mutable_parameter_block_sizes()->push_back(type.ambientDim());
    if (type.ambientDim() != type.tangentDim()) needs_lifting_ = true;
  }
}

bool FactorCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                  double** jacobians) const {
  if (jacobians == nullptr) return factor_->evaluate(parameters, residuals, nullptr);
  if (!needs_lifting_) return factor_->evaluate(parameters, residuals, jacobians);

  // Pose3 blocks: evaluate the tangent Jacobian into scratch, then widen each
  // row by a zero column (see the file comment of ceres_adapters.h).
  const auto& types = factor_->variableTypes();
  const int m = factor_->residualDim();
  constexpr int kMaxBlocks = 16;
  thread_local std::vector<double> scratch;
  double* tangent[kMaxBlocks];
  std::vector<double*> tangent_heap;
  double** tangent_ptrs = tangent;
  if (types.size() > static_cast<std::size_t>(kMaxBlocks)) {
    tangent_heap.resize(types.size());
    tangent_ptrs = tangent_heap.data();
  }
  std::size_t needed = 0;
  for (const auto& t : types) needed += static_cast<std::size_t>(m * t.tangentDim());
  if (scratch.size() < needed) scratch.resize(needed);
  std::size_t offset = 0;
  for (std::size_t k = 0; k < types.size(); ++k) {
    if (jacobians[k] == nullptr) {
      tangent_ptrs[k] = nullptr;
    } else if (types[k].ambientDim() == types[k].tangentDim()) {
      tangent_ptrs[k] = jacobians[k];
    } else {
      tangent_ptrs[k] = scratch.data() + offset;
      offset += static_cast<std::size_t>(m * types[k].tangentDim());
    }
  }
  if (!factor_->evaluate(parameters, residuals, tangent_ptrs)) return false;
  for (std::size_t k = 0; k < types.size(); ++k) {
    if (jacobians[k] == nullptr || tangent_ptrs[k] == jacobians[k]) continue;
    const int na = types[k].ambientDim(), nt = types[k].tangentDim();
    for (int r = 0; r < m; ++r) {
      double* dst = jacobians[k] + r * na;
      const double* src = tangent_ptrs[k] + r * nt;
      for (int c = 0; c < nt; ++c) dst[c] = src[c];
      for (int c = nt; c < na; ++c) dst[c] = 0.0;
    }
  }
  return true;
}

void KernelLoss::Evaluate(double sq_norm, double out[3]) const {
  const auto rho = kernel_.evaluate(sq_norm);
  out[0] = rho[0];
  out[1] = rho[1];
  out[2] = rho[2];
}

}  // namespace omnimapper::backend::internal
