#include "omnimapper/core/graph/factor.h"

#include "omnimapper/core/base/check.h"

#include <cassert>
#include <limits>


namespace omnimapper::core {

Factor::Factor(std::vector<Key> keys, std::vector<VariableType> types, NoiseModel noise,
               RobustKernel kernel)
    : keys_(std::move(keys)), types_(std::move(types)), noise_(std::move(noise)), kernel_(kernel) {
  OMNIMAPPER_CHECK(keys_.size() == types_.size() && !keys_.empty() && noise_.dim() != 0,
                   "Factor: {} keys, {} types, residual dim {}", keys_.size(), types_.size(),
                   noise_.dim());
}

void Factor::checkResidualDim(const char* factor, bool ok, int noise_dim, int expected_dim) {
  OMNIMAPPER_CHECK(ok, "{}: noise model of dimension {} for a residual of dimension {}", factor,
                   noise_dim, expected_dim);
}

bool Factor::evaluate(const double* const* x, double* residual, double* const* jacobians) const {
  if (!evaluateError(x, residual, jacobians)) return false;
  noise_.whitenInPlace(residual);
  if (jacobians != nullptr) {
    for (std::size_t k = 0; k < keys_.size(); ++k) {
      if (jacobians[k] != nullptr) noise_.whitenJacobianInPlace(jacobians[k], types_[k].tangentDim());
    }
  }
  return true;
}

double Factor::chi2(const double* const* x) const {
  double r[64];
  std::vector<double> heap;
  double* buf = r;
  if (residualDim() > 64) {
    heap.resize(static_cast<std::size_t>(residualDim()));
    buf = heap.data();
  }
  if (!evaluate(x, buf, nullptr)) return std::numeric_limits<double>::infinity();
  double s = 0.0;
  for (int i = 0; i < residualDim(); ++i) s += buf[i] * buf[i];
  return s;
}

double Factor::chi2(const Values& values) const {
  std::vector<const double*> x(keys_.size());
  for (std::size_t k = 0; k < keys_.size(); ++k) x[k] = values.at(keys_[k]).data();
  return chi2(x.data());
}

Eigen::VectorXd Factor::whitenedResidual(const Values& values) const {
  std::vector<const double*> x(keys_.size());
  for (std::size_t k = 0; k < keys_.size(); ++k) x[k] = values.at(keys_[k]).data();
  Eigen::VectorXd r(residualDim());
  if (!evaluate(x.data(), r.data(), nullptr)) r.setConstant(std::numeric_limits<double>::quiet_NaN());
  return r;
}

}  // namespace omnimapper::core
