// Registration of a built-in plugin class under its type name (private: not
// installed, included by plugin .cpp files only): the registry gets the
// class's factory (plugin_params.h) and its parameter table, so every
// plugin's register function names each class once.
#pragma once

#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "plugin_params.h"

namespace omnimapper::plugins::detail {

/// Measurement plugin P (static optionsFrom, create and schema) as `type`.
template <typename P>
core::Status registerMeasurement(core::PluginRegistry& registry, const std::string& type) {
  return registry.registerMeasurementPlugin(type, factoryOf<core::MeasurementPlugin, P>(),
                                            P::schema().table());
}

/// Pose plugin P (static optionsFrom, create and schema) as `type`.
template <typename P>
core::Status registerPose(core::PluginRegistry& registry, const std::string& type) {
  return registry.registerPosePlugin(type, factoryOf<core::PosePlugin, P>(), P::schema().table());
}

/// Output plugin P (static optionsFrom and schema, constructed from its options) as `type`.
template <typename P>
core::Status registerOutput(core::PluginRegistry& registry, const std::string& type) {
  return registry.registerOutputPlugin(type, outputFactoryOf<P>(), P::schema().table());
}

}  // namespace omnimapper::plugins::detail
