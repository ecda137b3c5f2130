#include "omnimapper/core/graph/prior_factor.h"

#include <spdlog/spdlog.h>

#include <cstdlib>

namespace omnimapper::core {

PriorFactor::PriorFactor(Key key, Variable z, NoiseModel noise, RobustKernel kernel)
    : Factor({key}, {z.type()}, std::move(noise), kernel), z_(std::move(z)) {
  checkResidualDim("PriorFactor", residualDim() == z_.type().tangentDim(), residualDim(),
                   z_.type().tangentDim());
}

std::string PriorFactor::typeName() const { return "Prior" + z_.type().name(); }

bool PriorFactor::evaluateError(const double* const* x, double* error,
                                double* const* jacobians) const {
  localCoordinates(z_.type(), z_.data(), x[0], error);
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    localCoordinatesJacobian(z_.type(), z_.data(), x[0], jacobians[0]);
  }
  return true;
}

}  // namespace omnimapper::core
