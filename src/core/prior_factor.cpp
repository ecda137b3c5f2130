#include "omnimapper/core/prior_factor.h"

#include <cstdlib>

#include <spdlog/spdlog.h>

namespace omnimapper::core {

namespace {

// The header's precondition on the noise model's size. A mismatch would make
// evaluate() write past the caller's residual/Jacobian buffers, so it is a
// broken invariant: abort like Factor's own constructor checks.
void checkDims(const char* factor, bool ok, int noise_dim, int expected_dim) {
  if (!ok) {
    spdlog::critical("{}: noise model of dimension {} for a residual of dimension {}", factor,
                     noise_dim, expected_dim);
    std::abort();
  }
}

}  // namespace

PriorFactor::PriorFactor(Key key, Variable z, NoiseModel noise, RobustKernel kernel)
    : Factor({key}, {z.type()}, std::move(noise), kernel), z_(std::move(z)) {
  checkDims("PriorFactor", residualDim() == z_.type().tangentDim(), residualDim(),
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
