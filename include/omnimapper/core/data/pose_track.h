// PoseTrack2: the poses of the measurements between two keyframes, relative to
// the first, as a front end tracked them -- the raw data a 2D front end
// (scan_matcher_2d) attaches to each keyframe (Mapper::attachSensorData) so
// that an output can write a pose at every measurement, not only at the
// keyframes: the optimised keyframe pose composed with the tracked motion
// (trajectory output, `every_measurement`).
//
// Frames: every pose is T_kf_base(t), the base frame at the measurement's
// stamp in the base frame of the keyframe the track is attached to. `next`
// closes the track: the following keyframe's key and T_kf_next as tracked,
// so a reader can spread the difference between the tracked and the optimised
// T_kf_next over the track (a keyframe that is the last has no `next`).
// Immutable once attached; safe to read from any thread.
#pragma once

#include <optional>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

struct PoseTrack2 : RawData {
  struct Entry {
    Timestamp stamp;
    Pose2 T_kf_base;  ///< at `stamp`, in the keyframe's base frame
    double path = 0.0;  ///< metres travelled from the keyframe (tracked), for blending
  };
  /// Measurements strictly between the keyframe and `next`, in time order.
  std::vector<Entry> entries;
  struct Next {
    Key key;
    Timestamp stamp;  ///< the next keyframe's
    Pose2 T_kf_next;  ///< the next keyframe as tracked
    double path = 0.0;  ///< metres travelled from the keyframe to it
  };
  std::optional<Next> next;

  std::size_t byteSize() const override {
    return sizeof(*this) + entries.capacity() * sizeof(Entry);
  }
};

}  // namespace omnimapper::core
