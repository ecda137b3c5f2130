#include "omnimapper/core/graph/linearized_factor.h"

#include "omnimapper/core/base/check.h"



namespace omnimapper::core {

std::vector<VariableType> LinearizedFactor::typesOf(const std::vector<Variable>& x0) {
  std::vector<VariableType> types;
  types.reserve(x0.size());
  for (const auto& v : x0) types.push_back(v.type());
  return types;
}

LinearizedFactor::LinearizedFactor(std::vector<Key> keys, std::vector<Variable> linearization_point,
                                   Eigen::MatrixXd A, Eigen::VectorXd b)
    : Factor(std::move(keys), typesOf(linearization_point), NoiseModel::unit(static_cast<int>(A.rows()))),
      x0_(std::move(linearization_point)),
      A_(std::move(A)),
      b_(std::move(b)) {
  int offset = 0;
  for (const auto& v : x0_) {
    offsets_.push_back(offset);
    offset += v.type().tangentDim();
  }
  // Was an assert, compiled out in Release where a mismatch reads/writes out
  // of bounds; the stack buffers in evaluateError also need n <= kMaxVariableDim.
  bool ok = offset == A_.cols() && b_.size() == A_.rows();
  for (const auto& v : x0_) ok = ok && v.type().tangentDim() <= kMaxVariableDim;
  OMNIMAPPER_CHECK(ok, "LinearizedFactor: A is {}x{}, b has {} rows, tangent dimensions sum to {}",
                   A_.rows(), A_.cols(), b_.size(), offset);
}

// e = A d + b with d_k = localCoordinates(x0_k, x_k); de/dx_k = A_k * dd_k/dx_k.
bool LinearizedFactor::evaluateError(const double* const* x, double* error,
                                     double* const* jacobians) const {
  const int m = static_cast<int>(A_.rows());
  Eigen::Map<Eigen::VectorXd> e(error, m);
  e = b_;
  double delta[kMaxVariableDim];
  double dlocal[kMaxVariableDim * kMaxVariableDim];
  for (std::size_t k = 0; k < x0_.size(); ++k) {
    const VariableType& type = x0_[k].type();
    const int n = type.tangentDim();
    localCoordinates(type, x0_[k].data(), x[k], delta);
    e.noalias() += A_.middleCols(offsets_[k], n) * Eigen::Map<const Eigen::VectorXd>(delta, n);
    if (jacobians != nullptr && jacobians[k] != nullptr) {
      localCoordinatesJacobian(type, x0_[k].data(), x[k], dlocal);
      Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> D(dlocal, n, n);
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[k], m, n);
      J.noalias() = A_.middleCols(offsets_[k], n) * D;
    }
  }
  return true;
}

}  // namespace omnimapper::core
