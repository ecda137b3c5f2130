// PriorFactor: an absolute measurement z of one variable of any type, with
// error e = localCoordinates(z, x) (tangent units: metres, radians).
#pragma once

#include "omnimapper/core/graph/factor.h"

namespace omnimapper::core {

class PriorFactor : public Factor {
 public:
  /// `noise.dim()` must equal z.type().tangentDim().
  PriorFactor(Key key, Variable z, NoiseModel noise, RobustKernel kernel = RobustKernel());
  std::string typeName() const override;
  const Variable& measurement() const { return z_; }

 protected:
  bool evaluateError(const double* const* x, double* error, double* const* jacobians) const override;

 private:
  Variable z_;
};

}  // namespace omnimapper::core
