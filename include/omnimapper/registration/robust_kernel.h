// Robust kernels as IRLS weights for the Gauss-Newton solver.
#pragma once

#include <string>

#include "omnimapper/core/base/status.h"

namespace omnimapper::registration {

enum class Kernel { kNone, kHuber, kCauchy, kGemanMcClure };

/// "none", "huber", "cauchy", "geman_mcclure".
const char* toString(Kernel kernel);
core::Result<Kernel> parseKernel(const std::string& text);

/// The IRLS weight w(e) = rho'(e) / e for a residual of norm `e` (metres, or the
/// Mahalanobis norm for GICP) and kernel width `scale` (> 0, same unit):
///   none            1
///   Huber           1 if e <= s, else s / e
///   Cauchy          1 / (1 + (e/s)^2)
///   Geman-McClure   (s^2 / (s^2 + e^2))^2
double kernelWeight(Kernel kernel, double e, double scale);

/// The kernel's cost rho(e) (rho'(e) / e = kernelWeight): e^2 / 2 for none;
/// Huber e^2 / 2 or s (e - s / 2); Cauchy s^2 / 2 log(1 + (e/s)^2);
/// Geman-McClure s^2 / 2 * e^2 / (s^2 + e^2).
double kernelCost(Kernel kernel, double e, double scale);

}  // namespace omnimapper::registration
