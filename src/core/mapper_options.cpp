#include "omnimapper/core/mapper/mapper_options.h"

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/base/param_range.h"

namespace omnimapper::core {

namespace {
constexpr EnumName<AnchorMode> kAnchorModeNames[] = {{AnchorMode::kPrior, "prior"},
                                                     {AnchorMode::kConstant, "constant"},
                                                     {AnchorMode::kNone, "none"}};
constexpr EnumName<HistoryMode> kHistoryModeNames[] = {{HistoryMode::kAuto, "auto"},
                                                       {HistoryMode::kFull, "full"},
                                                       {HistoryMode::kBounded, "bounded"}};
}  // namespace

std::string toString(HistoryMode mode) { return enumName(kHistoryModeNames, mode); }

Result<HistoryMode> parseHistoryMode(const std::string& text) {
  return parseEnum(kHistoryModeNames, text, "history mode");
}

std::string toString(AnchorMode mode) { return enumName(kAnchorModeNames, mode); }

Result<AnchorMode> parseAnchorMode(const std::string& text) {
  return parseEnum(kAnchorModeNames, text, "anchor mode");
}

Status MapperOptions::validate() const {
  if (dimension != 2 && dimension != 3) {
    return Status::Error("mapper.dimension = " + std::to_string(dimension) + " must be 2 or 3");
  }
  return firstError({
      checkRange("mapper.commit_delay", commit_delay_s, ParamRange::closed(0.0, 1e6)),
      checkRange("mapper.time_tolerance_ns", static_cast<double>(time_tolerance_ns),
                 ParamRange::closed(0.0, 1e12)),
      checkRange("mapper.max_source_wait", max_source_wait_s, ParamRange::closed(0.0, 1e6)),
      checkRange("mapper.null_motion.sigma_translation", null_motion_sigma_translation,
                 ParamRange::openLow(0.0, 1e6)),
      checkRange("mapper.null_motion.sigma_rotation", null_motion_sigma_rotation,
                 ParamRange::openLow(0.0, 1e6)),
      checkRange("mapper.anchor.sigma_translation", anchor_sigma_translation,
                 ParamRange::openLow(0.0, 1e6)),
      checkRange("mapper.anchor.sigma_rotation", anchor_sigma_rotation,
                 ParamRange::openLow(0.0, 1e6)),
  });
}

}  // namespace omnimapper::core
