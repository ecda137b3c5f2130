#include "omnimapper/registration/robust_kernel.h"

#include <cmath>

#include "omnimapper/core/base/enum_names.h"

namespace omnimapper::registration {

namespace {
constexpr core::EnumName<Kernel> kKernelNames[] = {{Kernel::kNone, "none"},
                                                   {Kernel::kHuber, "huber"},
                                                   {Kernel::kCauchy, "cauchy"},
                                                   {Kernel::kGemanMcClure, "geman_mcclure"}};
}  // namespace

const char* toString(Kernel kernel) { return core::enumName(kKernelNames, kernel); }

core::Result<Kernel> parseKernel(const std::string& text) {
  return core::parseEnum(kKernelNames, text, "robust kernel");
}

// The weights are rho'(e) / e of the costs below, the standard IRLS
// reweighting (Zhang, "Parameter estimation techniques: a tutorial with
// application to conic fitting", Image and Vision Computing 1997, the
// M-estimator table).
double kernelWeight(Kernel kernel, double e, double s) {
  switch (kernel) {
    case Kernel::kHuber:
      return e <= s ? 1.0 : s / e;
    case Kernel::kCauchy: {
      const double u = e / s;
      return 1.0 / (1.0 + u * u);
    }
    case Kernel::kGemanMcClure: {
      const double s2 = s * s;
      const double d = s2 + e * e;
      return (s2 * s2) / (d * d);
    }
    case Kernel::kNone:
      break;
  }
  return 1.0;
}

double kernelCost(Kernel kernel, double e, double s) {
  switch (kernel) {
    case Kernel::kHuber:
      return e <= s ? 0.5 * e * e : s * (e - 0.5 * s);
    case Kernel::kCauchy: {
      const double u = e / s;
      return 0.5 * s * s * std::log1p(u * u);
    }
    case Kernel::kGemanMcClure: {
      const double e2 = e * e;
      return 0.5 * s * s * e2 / (s * s + e2);
    }
    case Kernel::kNone:
      break;
  }
  return 0.5 * e * e;
}

}  // namespace omnimapper::registration
