// Building the objects of one run from a config (private to src/runner):
// reader, memory budget, plugins, mapper with the Ceres backend, clock, and
// the sensor -> subscribers table the run loop dispatches with.
#pragma once

#include <spdlog/spdlog.h>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/clock.h"
#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/data/memory_budget.h"
#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/plugin/pose_plugin.h"
#include "omnimapper/runner/run_mapping.h"

namespace omnimapper::runner::detail {

/// The "runner" logger.
spdlog::logger& runnerLogger();

/// The plugins that receive one sensor's elements.
struct Subscribers {
  std::vector<core::PosePlugin*> pose;
  std::vector<core::MeasurementPlugin*> measurement;
  bool needs_raw = false;  ///< some subscriber reads element.raw
  /// A measurement plugin needs the raw data until its factor exists.
  bool keep_until_factor = false;
};

struct RunSetup {
  std::unique_ptr<core::DatasetReader> reader;
  std::shared_ptr<core::MemoryBudget> budget;
  std::unique_ptr<core::Mapper> mapper;
  std::vector<std::shared_ptr<core::PosePlugin>> pose_plugins;
  std::vector<std::shared_ptr<core::MeasurementPlugin>> measurement_plugins;
  std::unique_ptr<core::PlaybackClock> clock;
  std::map<std::string, Subscribers> subscribers;
  /// The span the progress fraction refers to (dataset extent clipped to the window).
  std::optional<core::TimeRange> extent;
};

/// Everything is created and wired; nothing has started. The error names the
/// config file and the plugin or key at fault.
core::Result<RunSetup> buildRun(const io::Config& config, const core::PluginRegistry& registry,
                                const RunControl& control);

/// Sets spdlog's global level (every logger, also those made later).
core::Status applyLogLevel(const std::string& level);

}  // namespace omnimapper::runner::detail
