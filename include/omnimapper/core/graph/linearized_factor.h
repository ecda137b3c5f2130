// LinearizedFactor: a Gaussian factor frozen at a linearisation point, the
// result of marginalising variables out of the graph (fixed-lag smoothing).
//
//   e(x) = A * [localCoordinates(x0_k, x_k)]_k + b
//
// with A (m x n, n the sum of tangent sizes) and b given already whitened
// (unit noise). Its cost 0.5 |e|^2 equals, up to a constant, the quadratic
// form of the Schur complement the marginalisation produced.
#pragma once

#include <vector>

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

class LinearizedFactor : public Factor {
 public:
  LinearizedFactor(std::vector<Key> keys, std::vector<Variable> linearization_point,
                   Eigen::MatrixXd A, Eigen::VectorXd b);
  std::string typeName() const override { return "Linearized"; }
  const Eigen::MatrixXd& A() const { return A_; }
  const Eigen::VectorXd& b() const { return b_; }
  const std::vector<Variable>& linearizationPoint() const { return x0_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  static std::vector<VariableType> typesOf(const std::vector<Variable>& x0);
  std::vector<Variable> x0_;
  Eigen::MatrixXd A_;
  Eigen::VectorXd b_;
  std::vector<int> offsets_;
};

}  // namespace omnimapper::core
