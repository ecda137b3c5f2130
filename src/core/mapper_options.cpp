#include "omnimapper/core/mapper/mapper_options.h"

#include <cmath>

#include "omnimapper/core/base/enum_names.h"

namespace omnimapper::core {

namespace {
constexpr EnumName<AnchorMode> kAnchorModeNames[] = {{AnchorMode::kPrior, "prior"},
                                                     {AnchorMode::kConstant, "constant"},
                                                     {AnchorMode::kNone, "none"}};
}  // namespace

std::string toString(AnchorMode mode) { return enumName(kAnchorModeNames, mode); }

Result<AnchorMode> parseAnchorMode(const std::string& text) {
  return parseEnum(kAnchorModeNames, text, "anchor mode");
}

namespace {

Status checkRange(const char* name, double value, double lo, double hi, bool lo_open) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return Status::Ok();
  return Status::Error(std::string("mapper.") + name + " = " + std::to_string(value) +
                       " is out of range " + (lo_open ? "(" : "[") + std::to_string(lo) + ", " +
                       std::to_string(hi) + "]");
}

}  // namespace

Status MapperOptions::validate() const {
  if (dimension != 2 && dimension != 3) {
    return Status::Error("mapper.dimension = " + std::to_string(dimension) + " must be 2 or 3");
  }
  struct Check {
    const char* name;
    double value, lo, hi;
    bool lo_open;
  };
  const Check checks[] = {
      {"commit_delay", commit_delay_s, 0.0, 1e6, false},
      {"time_tolerance_ns", static_cast<double>(time_tolerance_ns), 0.0, 1e12, false},
      {"max_source_wait", max_source_wait_s, 0.0, 1e6, false},
      {"null_motion.sigma_translation", null_motion_sigma_translation, 0.0, 1e6, true},
      {"null_motion.sigma_rotation", null_motion_sigma_rotation, 0.0, 1e6, true},
      {"anchor.sigma_translation", anchor_sigma_translation, 0.0, 1e6, true},
      {"anchor.sigma_rotation", anchor_sigma_rotation, 0.0, 1e6, true},
  };
  for (const Check& c : checks) {
    if (Status s = checkRange(c.name, c.value, c.lo, c.hi, c.lo_open); !s) return s;
  }
  return Status::Ok();
}

}  // namespace omnimapper::core
