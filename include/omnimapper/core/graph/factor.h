// Factor: one measurement term of the factor graph, independent of any solver.
//
// Contract for implementers: a factor names the keys it constrains and the
// type of each, and evaluates its *unwhitened* error e(x) with the Jacobians
// de/d(delta_k) on each variable's tangent space, where x_k is perturbed by
// the shared retraction (variable.h: retract). The base class whitens with
// the noise model; the robust kernel, if any, is applied by the backend.
// Adding a factor type means subclassing Factor; no backend code changes.
//
// Thread-safety: evaluate() is const and must be safe to call concurrently
// (backends evaluate residual blocks in parallel). Factors are immutable once
// built and shared as std::shared_ptr<const Factor>.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/graph/values.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core {

class Factor {
 public:
  /// `keys` and `types` have equal length; `noise.dim()` is the residual size.
  Factor(std::vector<Key> keys, std::vector<VariableType> types, NoiseModel noise,
         RobustKernel kernel = RobustKernel());
  virtual ~Factor() = default;
  Factor(const Factor&) = default;
  Factor& operator=(const Factor&) = delete;

  const std::vector<Key>& keys() const { return keys_; }
  const std::vector<VariableType>& variableTypes() const { return types_; }
  int residualDim() const { return noise_.dim(); }
  const NoiseModel& noiseModel() const { return noise_; }
  const RobustKernel& robustKernel() const { return kernel_; }
  /// Short type name for logs and graph export, e.g. "BetweenPose2".
  virtual std::string typeName() const = 0;

  /// Whitened residual r = R e(x) and whitened tangent Jacobians. x[k] points
  /// at the ambient parameters of keys()[k]. jacobians may be null, and so may
  /// each jacobians[k]; jacobians[k] is residualDim x tangentDim(k), row-major.
  /// Returns false when the error cannot be evaluated at x (e.g. a point at the
  /// sensor origin for a bearing); the solver then rejects the step.
  bool evaluate(const double* const* x, double* residual, double* const* jacobians) const;

  /// |R e(x)|^2, without the robust kernel (g2o's chi2 of this edge).
  double chi2(const double* const* x) const;
  /// Same, reading the variables from `values` (CHECK-fails on a missing key).
  double chi2(const Values& values) const;
  /// The whitened residual at `values` (for tests and diagnostics).
  Eigen::VectorXd whitenedResidual(const Values& values) const;

 protected:
  /// For subclass constructors: aborts (a broken invariant, like the base
  /// constructor's checks) when `ok` is false, i.e. the noise model's size does
  /// not match the residual; evaluate() would otherwise write past its buffers.
  static void checkResidualDim(const char* factor, bool ok, int noise_dim, int expected_dim);

  /// Unwhitened error e(x) and de/d(delta_k); same layout as evaluate().
  virtual bool evaluateError(const double* const* x, double* error,
                             double* const* jacobians) const = 0;

 private:
  std::vector<Key> keys_;
  std::vector<VariableType> types_;
  NoiseModel noise_;
  RobustKernel kernel_;
};

using FactorPtr = std::shared_ptr<const Factor>;

}  // namespace omnimapper::core
