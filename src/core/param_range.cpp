#include "omnimapper/core/base/param_range.h"

#include <cmath>
#include <cstdio>

namespace omnimapper::core {

std::string formatNumber(double value) {
  // %g keeps messages and tables short: never the 309 digits std::to_string
  // prints for DBL_MAX, nor "0.000000" for a small sigma.
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", value);
  return buf;
}

bool ParamRange::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above_min = min_open ? v > min : v >= min;
  const bool below_max = max_open ? v < max : v <= max;
  return above_min && below_max;
}

std::string ParamRange::toString() const {
  // Only any() reads "any": the config parser's (-inf, inf] bounds stay spelled out.
  if (min == -kInf && max == kInf && !min_open && !max_open) return "any";
  return std::string(min_open ? "(" : "[") + formatNumber(min) + ", " + formatNumber(max) +
         (max_open ? ")" : "]");
}

Status checkRange(const std::string& name, double value, const ParamRange& range,
                  const std::string& unit) {
  if (range.contains(value)) return Status::Ok();
  return Status::Error(name + " = " + formatNumber(value) + " is out of range " + range.toString() +
                       (unit.empty() ? "" : " " + unit));
}

Status firstError(std::initializer_list<Status> checks) {
  for (const Status& s : checks) {
    if (!s.ok()) return s;
  }
  return Status::Ok();
}

}  // namespace omnimapper::core
