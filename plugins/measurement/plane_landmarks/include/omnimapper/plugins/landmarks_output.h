// LandmarksOutput ("landmarks"): the map's landmarks as JSON (OUT/<basename>.json,
// default landmarks.json; written atomically). docs/plugins/landmarks.md.
//
// Planes: every Plane3 estimate, with the boundary rebuilt at the optimised
// poses -- each PlaneObservations entry attached by plane_landmarks is moved
// into the world with its pose's estimate (T_world_base; the observations are
// in the base frame), projected onto the plane's estimate, and all of a
// landmark's boundaries are merged into one convex hull (Trevor et al. 2012).
// Points: every Point3 estimate. World frame, metres; see docs/plane_frames.md.
//
// Format (version 1):
//   {"format": "omnimapper landmarks", "version": 1, "frame": "world",
//    "planes": [{"key": "p0", "normal": [nx, ny, nz], "d": d,
//                "observations": poses, "measurements": factors, "area_m2": a, "hull": [[x, y, z],
//                ...]}, ...],
//    "points": [{"key": "l0", "position": [x, y, z]}, ...]}
// Runs on the Mapper's commit thread (output_plugin.h).
#pragma once

#include <string>
#include <vector>

#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/core/plugin/file_output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct LandmarksOutputOptions : core::FileOutputOptions {
  LandmarksOutputOptions() : FileOutputOptions("landmarks") {}
  /// Planes seen from fewer poses are left out of the file (>= 1).
  int min_observations = 1;
};

/// One plane of the file.
struct PlaneMapEntry {
  core::Key key;
  Eigen::Vector4d plane;         ///< (n, d), world
  std::size_t observations = 0;  ///< distinct poses that saw it
  std::size_t measurements = 0;  ///< pose-plane factors (a pose may see it as two segments)
  double area = 0.0;             ///< m^2 of the hull
  std::vector<Eigen::Vector3d> hull;
};

/// The planes of `snapshot` as described above, in key order.
std::vector<PlaneMapEntry> buildPlaneMap(const core::MapSnapshot& snapshot, int min_observations);
/// The JSON text of the file.
std::string landmarksJson(const core::MapSnapshot& snapshot, int min_observations);

class LandmarksOutput : public core::FileOutputPlugin<LandmarksOutputOptions> {
 public:
  using FileOutputPlugin::FileOutputPlugin;
  static core::Result<LandmarksOutputOptions> optionsFrom(const core::ParameterMap& params);
  static const core::ParamSchema<LandmarksOutputOptions>& schema();

 private:
  core::Status write(const core::MapSnapshot& snapshot) override;
};

}  // namespace omnimapper::plugins
