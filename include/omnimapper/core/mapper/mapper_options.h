// MapperOptions: the trajectory manager's settings (see mapper.h). Plain
// struct with documented defaults; the YAML layer fills it and calls
// validate().
#pragma once

#include <cstdint>
#include <string>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

/// How the gauge freedom of the map is fixed.
enum class AnchorMode {
  kPrior,     ///< a prior factor on the first committed pose (anchor sigmas)
  kConstant,  ///< the first committed pose is held constant in the backend
  kNone       ///< nothing (absolute measurements such as GPS fix the map)
};

std::string toString(AnchorMode mode);
/// "prior", "constant" or "none".
Result<AnchorMode> parseAnchorMode(const std::string& text);

/// What the Mapper keeps of the past (mapper.h, "History").
enum class HistoryMode {
  kAuto,    ///< bounded with a fixed_lag backend, full otherwise
  kFull,    ///< every pose and factor of the run stays in the graph and the snapshots
  kBounded  ///< poses the fixed-lag backend marginalised retire (fixed_lag only)
};

std::string toString(HistoryMode mode);
/// "auto", "full" or "bounded".
Result<HistoryMode> parseHistoryMode(const std::string& text);

struct MapperOptions {
  /// 2: poses are Pose2 (SE(2)); 3: Pose3 (SE(3)).
  int dimension = 3;

  /// Queueing window, seconds of dataset time: factors and poses newer than
  /// latest_time - commit_delay_s are held back so slower plugins can catch
  /// up before the interval is joined by continuous sources. Range [0, 1e6].
  double commit_delay_s = 0.0;
  /// getSymbolAtTime(t) reuses an existing pose within this many nanoseconds
  /// (the nearest one); 0 means exact match only. Range [0, 1e12].
  std::int64_t time_tolerance_ns = 0;
  /// How long (dataset seconds beyond the window) an interval waits for a
  /// pose source that answers "not yet available" before it is treated as
  /// "never" (counted in MapperStatistics::source_timeouts). Range [0, 1e6].
  double max_source_wait_s = 1.0;

  /// Null motion model: the weak identity between factor that keeps the chain
  /// connected when no pose source can answer. Metres and radians (rotation
  /// angle). Range (0, 1e6].
  double null_motion_sigma_translation = 1.0;
  double null_motion_sigma_rotation = 1.0;

  AnchorMode anchor = AnchorMode::kPrior;
  /// Sigmas of the anchor prior, metres and radians. Range (0, 1e6].
  double anchor_sigma_translation = 1e-6;
  double anchor_sigma_rotation = 1e-6;
  /// Initial value of the first pose (T_world_base), for dimension 2 / 3.
  Pose2 initial_pose2;
  Pose3 initial_pose3;

  /// Run Backend::update() in every commit() that added something.
  bool optimize_on_commit = true;
  /// finish() ends with a full Backend::optimizeBatch().
  bool batch_on_finish = true;

  /// What the Mapper keeps of the past (see HistoryMode and mapper.h).
  HistoryMode history = HistoryMode::kAuto;

  /// Error naming the first field out of range.
  Status validate() const;
};

}  // namespace omnimapper::core
