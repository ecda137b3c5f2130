// Config: one YAML file describing a mapping run, parsed at the edge into
// plain option structs (docs/config.md lists every key with its default,
// unit and range). Nothing past this header sees a YAML node.
//
//   dataset:  reader type, path, stream/window mode, error policy, laziness,
//             memory budget and the reader's own parameters
//   sensors:  id, frame name and the static extrinsic T_base_sensor
//   plugins:  pose and measurement plugins {type, name, kind, sensors, params}
//   backend:  every core::BackendOptions field
//   mapper:   every core::MapperOptions field
//   clock:    core::PlaybackOptions
//   output:   output folder and output plugins
//   run:      run-loop settings (commit cadence, what a bad element does)
//   logging:  log level
//
// Errors: every problem is a Status naming "<file>:<line>:<column>: <key
// path>: <what was expected>" -- unknown or misspelt keys (with a "did you
// mean" suggestion), wrong types, out-of-range values, duplicate keys and
// YAML syntax errors. A missing file names the path. Parsing stops at the
// first error. Plugin parameters are not interpreted here: they are copied
// into a core::ParameterMap with their source lines, and each plugin's
// factory validates them.
//
// Units: seconds, metres, radians. Times in the dataset section are dataset
// time (the stamps in the files). Relative dataset paths are resolved against
// the folder of the config file; the output folder is resolved against the
// working directory.
//
// Thread-safety: plain values; parse functions are reentrant.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "omnimapper/core/graph/backend.h"
#include "omnimapper/core/data/clock.h"
#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/mapper/mapper_options.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::io {

/// The `dataset` section.
struct DatasetConfig {
  /// Registered reader type (PluginRegistry::createDatasetReader), e.g. "csv_log". Required.
  std::string type;
  /// Folder or file of the dataset; a relative path in the file is resolved
  /// against the config file's folder. Passed to the reader as parameter "path".
  std::filesystem::path path;
  /// stream: every element; window (core kTimeWindow): start <= stamp <= end.
  core::ReadMode mode = core::ReadMode::kStream;
  /// Window bounds in dataset seconds; unset = unbounded on that side.
  std::optional<double> start_s;
  std::optional<double> end_s;
  /// What the reader does with malformed lines and unsorted or duplicate
  /// stamps (fail, skip, reorder). Passed as parameter "error_policy".
  OrderPolicy error_policy = OrderPolicy::kFail;
  /// true: raw data is read on demand (DatasetReader::load) when a plugin needs it.
  bool lazy = false;
  /// Upper bound on raw data held at once, MiB; 0 = unlimited (still tracked).
  double memory_budget_mb = 0.0;
  /// The reader's own parameters (context "dataset.params").
  core::ParameterMap params{"dataset.params"};
  int line = 0;  ///< 1-based line of the section (0: unknown)

  /// The core reader options these settings describe.
  core::ReaderOptions readerOptions() const;
};

/// One entry of `sensors`.
struct SensorConfig {
  std::string id;     ///< sensor id as the dataset names it
  std::string frame;  ///< frame name for logs and docs (default: the id)
  /// T_base_sensor: none (identity), planar [x, y, theta] or [x, y, z, qx, qy, qz, qw].
  std::variant<std::monostate, core::Pose2, core::Pose3> extrinsic;
  int line = 0;
};

/// A plugin instance (`plugins` entries and `output.plugins` entries).
struct PluginConfig {
  enum class Kind { kAuto, kPose, kMeasurement, kOutput };

  std::string type;  ///< registered type name
  std::string name;  ///< unique instance name (default: the type)
  /// kAuto: decided by which registry category knows `type`; `kind: pose` or
  /// `kind: measurement` disambiguates. Output plugins are always kOutput.
  Kind kind = Kind::kAuto;
  std::vector<std::string> sensors;  ///< subscribed sensor ids
  /// Parameters as written (context "plugins.<name>.params" or
  /// "output.plugins.<name>.params"); the runner adds the reserved keys
  /// "sensors" (comma-separated, when `sensors` is set) and, for output
  /// plugins, "output_dir".
  core::ParameterMap params;
  int line = 0;
};

/// One entry of `plugin_modules`: a plugin module (a shared library with the
/// entry points of core/plugin/plugin_module.h) to load before the run, so
/// the config can name the types it registers.
struct PluginModuleConfig {
  /// As written, resolved against the config file's folder when relative.
  std::filesystem::path path;
  int line = 0;  ///< 1-based line of the entry (0: unknown)
};

/// The `output` section.
struct OutputConfig {
  /// Folder for every output file, created when missing; relative to the working directory.
  std::filesystem::path dir = "omnimapper_output";
  std::vector<PluginConfig> plugins;
  /// Write `<dir>/report.html` (report::writeRunReport) at the end of a run.
  bool report = true;
};

/// What the run loop does when a plugin cannot use an element.
enum class ElementErrorPolicy {
  kFail,  ///< stop reading, finish the mapper, write outputs, report the error
  kSkip   ///< log it, count it in the summary, go on
};

/// The `run` section: settings of the run loop itself.
struct RunOptions {
  /// Dataset seconds between Mapper::commit() calls; 0 = after every element. Range [0, 1e6].
  double commit_period_s = 0.0;
  ElementErrorPolicy element_errors = ElementErrorPolicy::kFail;
};

/// The `logging` section.
struct LoggingConfig {
  /// trace, debug, info, warn, error, critical or off.
  std::string level = "info";
};

struct Config {
  std::filesystem::path file;  ///< where it was read from (empty for text)
  DatasetConfig dataset;
  /// More datasets merged with `dataset` by stamp (`datasets:` in YAML, whose
  /// first entry is `dataset`; `run --dataset A --dataset B`). Only their
  /// type, path, error_policy and params are their own: the stream's mode,
  /// window, laziness and memory budget are `dataset`'s. Sensor ids must be
  /// unique across all datasets (core::MergedDatasetReader).
  std::vector<DatasetConfig> extra_datasets;
  std::vector<SensorConfig> sensors;
  std::vector<PluginConfig> plugins;
  /// `plugin_modules:` user plugin modules, loaded in order before the run
  /// (runner::loadConfigPlugins).
  std::vector<PluginModuleConfig> plugin_modules;
  core::BackendOptions backend;
  core::MapperOptions mapper;
  core::PlaybackOptions clock;
  OutputConfig output;
  RunOptions run;
  LoggingConfig logging;

  /// Cross-checks after programmatic changes (CLI overrides): every options
  /// struct validates, the window is ordered, instance names are unique.
  core::Status validate() const;
};

/// Reads and parses a config file. Error when the file is missing or unreadable (naming the path).
core::Result<Config> loadConfig(const std::filesystem::path& path);

/// Parses YAML text; `name` appears in errors, `base_dir` resolves relative dataset paths.
core::Result<Config> parseConfig(const std::string& text, const std::string& name,
                                 const std::filesystem::path& base_dir = {});

/// `config` as YAML text that parseConfig() reads back into the same settings
/// (every section written out, defaults included; the dataset path as
/// resolved, plugin parameters with their types: integers as integers, reals
/// with a decimal point, lists of names as lists). What a run saves as
/// OUT/config.yaml: the config it used, command-line overrides applied.
/// Source lines and `file` are not kept.
std::string formatConfig(const Config& config);

/// "fail" / "skip" and back.
const char* elementErrorPolicyName(ElementErrorPolicy policy);
core::Result<ElementErrorPolicy> parseElementErrorPolicy(const std::string& text);

}  // namespace omnimapper::io
