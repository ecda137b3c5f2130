// GpsPlugin ("gps"): absolute position fixes (GPS/GNSS, total station,
// motion capture) as PositionFactor2/3 on the pose at each fix's stamp.
// See docs/plugins/gps.md.
//
// Input: elements of the subscribed sensors whose raw data is an
// io::NumericRecord with columns x, y (and z for a 3D map), in the world
// frame, metres; optional per-fix standard deviations `sigma` (all axes) or
// `sigma_x`, `sigma_y`, `sigma_z`. Fixes are expressed in the map's world
// frame after subtracting `origin` (use it for large UTM/ENU coordinates).
//
// Factor: e = t_world_base + R_world_base * lever_arm - z, with the lever
// arm (antenna position in the base frame, metres) from `lever_arm` or else
// the sensor's extrinsic translation (T_base_sensor at the fix time).
// Sigma: the record's when present, else `sigma` (horizontal) and `sigma_z`.
// Optionally robust (`robust: huber:1.0`).
//
// Works on the run-loop thread (no worker): each process() adds its factor
// before returning, so flush() has nothing to wait for.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct GpsOptions {
  std::vector<std::string> sensors;  ///< sensor ids of the fixes (at least one)
  double sigma = 1.0;                ///< m, x and y when the fix has none. Range (0, 1e6].
  double sigma_z = 0.0;              ///< m, vertical (3D); 0: same as sigma. Range [0, 1e6].
  /// Antenna position in the base frame (m); nullopt: the sensor extrinsic's translation.
  std::optional<Eigen::Vector3d> lever_arm;
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  ///< subtracted from every fix, m
  core::RobustKernel kernel;                         ///< none by default
  /// A fix closer than this (s) to the previous one used is skipped; 0 keeps all. [0, 1e9].
  double min_interval_s = 0.0;

  /// Ranges as in GpsPlugin::schema(), at least one sensor, finite vectors.
  core::Status validate() const;
};

class GpsPlugin : public core::MeasurementPluginBase<GpsOptions> {
 public:
  static core::Result<std::unique_ptr<GpsPlugin>> create(std::string name,
                                                         const GpsOptions& options);
  static core::Result<GpsOptions> optionsFrom(const core::ParameterMap& params);
  /// The parameters (docs/plugins/gps.md holds schema().table()).
  static const core::ParamSchema<GpsOptions>& schema();

  /// Adds one factor. Error for missing raw data or columns, a non-positive
  /// per-fix sigma, or a call before start().
  core::Status process(const core::Element& element) override;

  std::size_t fixesUsed() const { return used_; }
  std::size_t fixesSkipped() const { return skipped_; }

 private:
  GpsPlugin(std::string name, const GpsOptions& options)
      : MeasurementPluginBase(std::move(name), options) {}

  std::optional<core::Timestamp> last_used_;
  std::size_t used_ = 0;
  std::size_t skipped_ = 0;
};

/// Registers "gps" as a measurement plugin. Error when already registered.
core::Status registerGpsPlugin(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
