#include "omnimapper/core/mapper/mapper_options.h"

#include <spdlog/fmt/fmt.h>

#include <cmath>

namespace omnimapper::core {

std::string toString(AnchorMode mode) {
  switch (mode) {
    case AnchorMode::kPrior:
      return "prior";
    case AnchorMode::kConstant:
      return "constant";
    case AnchorMode::kNone:
      return "none";
  }
  return "prior";
}

Result<AnchorMode> parseAnchorMode(const std::string& text) {
  if (text == "prior") return AnchorMode::kPrior;
  if (text == "constant") return AnchorMode::kConstant;
  if (text == "none") return AnchorMode::kNone;
  return Status::Error("unknown anchor mode '" + text + "'; expected prior, constant or none");
}

namespace {

Status checkRange(const char* name, double value, double lo, double hi, bool lo_open) {
  const bool ok = std::isfinite(value) && (lo_open ? value > lo : value >= lo) && value <= hi;
  if (ok) return Status::Ok();
  return Status::Error(std::string("mapper.") + name + " = " + fmt::format("{}", value) +
                       " is out of range " + (lo_open ? "(" : "[") + fmt::format("{}", lo) + ", " +
                       fmt::format("{}", hi) + "]");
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
