// RobustKernel: an M-estimator applied to a factor's squared whitened
// residual s = |r|^2, in the same convention as Ceres' LossFunction:
// rho(s) with rho(s) ~= s for small s, and the factor's cost 0.5 * rho(s).
//
//   Huber(a):         rho = s                 for s <= a^2, 2 a sqrt(s) - a^2 otherwise
//   Cauchy(a):        rho = a^2 log(1 + s / a^2)
//   Geman-McClure(a): rho = a^2 s / (a^2 + s)
// with a the scale in units of the whitened residual (standard deviations).
#pragma once

#include <array>
#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

class RobustKernel {
 public:
  enum class Type { kNone, kHuber, kCauchy, kGemanMcClure };

  RobustKernel() = default;
  /// Rejects a non-positive or non-finite scale.
  static Result<RobustKernel> create(Type type, double scale);
  /// Parses "huber:1.0", "cauchy:2", "geman_mcclure:1" or "none".
  static Result<RobustKernel> parse(const std::string& text);

  Type type() const { return type_; }
  double scale() const { return scale_; }
  bool isNone() const { return type_ == Type::kNone; }
  /// rho(s), rho'(s), rho''(s) for s >= 0.
  std::array<double, 3> evaluate(double s) const;
  std::string toString() const;

 private:
  RobustKernel(Type type, double scale) : type_(type), scale_(scale) {}
  Type type_ = Type::kNone;
  double scale_ = 1.0;
};

}  // namespace omnimapper::core
