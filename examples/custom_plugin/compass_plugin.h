// A user-defined measurement plugin, written outside OmniMapper: a compass
// that measures the base's heading (yaw) in the world frame. It brings its
// own factor type and registers itself in the program's PluginRegistry --
// no OmniMapper file is edited.
//
// Input: csv_log elements (io::NumericRecord) with a column `heading`
// (radians, world frame) and optionally `sigma` (radians).
// Parameters: sensors (set by the runner), sigma (rad, default 0.05).
// 2D maps only (the factor constrains a Pose2's theta).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace compass_example {

namespace core = omnimapper::core;

/// e = wrap(theta - z): one residual on a Pose2's heading, radians.
class HeadingFactor : public core::Factor {
 public:
  HeadingFactor(core::Key pose, double heading, core::NoiseModel noise);
  std::string typeName() const override { return "Heading2"; }
  double measurement() const { return heading_; }

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  double heading_;
};

class CompassPlugin : public core::MeasurementPlugin {
 public:
  CompassPlugin(std::string name, std::vector<std::string> sensors, double sigma)
      : name_(std::move(name)), sensors_(std::move(sensors)), sigma_(sigma) {}

  std::string name() const override { return name_; }
  std::vector<std::string> sensors() const override { return sensors_; }
  core::Status start(core::MapperContext& context) override;
  core::Status process(const core::Element& element) override;

 private:
  std::string name_;
  std::vector<std::string> sensors_;
  double sigma_;
  core::MapperContext* context_ = nullptr;
};

/// The plugin library's one registration function ("compass").
core::Status registerCompassPlugin(core::PluginRegistry& registry);

}  // namespace compass_example
