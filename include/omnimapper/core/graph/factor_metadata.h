// FactorMetadata: where a factor came from -- the plugin, the time or time
// range it describes, and the dataset elements it was computed from (ids
// only, never raw data). The Mapper stores it on the high-level graph edge.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

/// A closed interval of dataset time [start, end]; start == end is an instant.
struct TimeRange {
  Timestamp start;
  Timestamp end;

  static TimeRange at(Timestamp t) { return {t, t}; }
  static TimeRange between(Timestamp a, Timestamp b) {
    return a <= b ? TimeRange{a, b} : TimeRange{b, a};
  }
  bool isInstant() const { return start == end; }
  bool contains(Timestamp t) const { return start <= t && t <= end; }
  bool overlaps(const TimeRange& o) const { return start <= o.end && o.start <= end; }
};

struct FactorMetadata {
  /// Instance name of the plugin that made the factor (e.g. "gps", "icp").
  std::string plugin;
  /// Time (instant) or time range the measurement describes. When unset the
  /// Mapper uses the span of the factor's pose variables.
  std::optional<TimeRange> time;
  /// Ids of the dataset elements the measurement was computed from.
  std::vector<ElementId> source_elements;
  /// A loop closure (counted separately in summaries and graph exports).
  bool loop_closure = false;
  /// The measurement as a vector for the graph export, when the factor type
  /// is not one the core knows how to read (between, prior, position).
  std::optional<Eigen::VectorXd> measurement;
};

}  // namespace omnimapper::core
