#include "run_setup.h"

#include "omnimapper/core/base/logger.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>
#include <variant>

#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/base/suggest.h"
#include "omnimapper/core/data/merged_dataset_reader.h"

namespace omnimapper::runner::detail {

using core::Result;
using core::Status;

spdlog::logger& runnerLogger() {
  static const std::shared_ptr<spdlog::logger> logger = core::namedLogger("runner");
  return *logger;
}

Status applyLogLevel(const std::string& level) {
  const auto lvl = spdlog::level::from_str(level);
  if (lvl == spdlog::level::off && level != "off") {
    return Status::Error("logging.level: unknown level '" + level + "'");
  }
  spdlog::set_level(lvl);
  return Status::Ok();
}

namespace {

std::string join(const std::vector<std::string>& v, const char* sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

std::string where(const io::Config& config, int line) {
  std::string w = config.file.empty() ? std::string("config") : config.file.string();
  if (line > 0) w += ":" + std::to_string(line);
  return w + ": ";
}

// The plugin's parameters plus the reserved keys the runner owns.
core::ParameterMap pluginParams(const io::PluginConfig& p, const io::Config& config) {
  core::ParameterMap params = p.params;
  if (!p.sensors.empty()) params.set("sensors", join(p.sensors, ","), p.line);
  if (p.kind == io::PluginConfig::Kind::kOutput) {
    params.set("output_dir", config.output.dir.string(), p.line);
  }
  return params;
}

// The config's extrinsics, then the dataset's calibration for the sensors the
// config leaves without one (a config entry always wins).
Status addSensorFrames(const io::Config& config, const core::DatasetReader& reader,
                       core::Mapper& mapper) {
  std::set<std::string> configured;
  for (const io::SensorConfig& s : config.sensors) {
    if (!std::holds_alternative<std::monostate>(s.extrinsic)) configured.insert(s.id);
  }
  for (const auto& [id, T_base_sensor] : reader.sensorExtrinsics()) {
    if (configured.count(id) == 0) mapper.sensorFrames().setStatic(id, T_base_sensor);
  }
  for (const io::SensorConfig& s : config.sensors) {
    if (const auto* p2 = std::get_if<core::Pose2>(&s.extrinsic)) {
      mapper.sensorFrames().setStatic(s.id, *p2);
    } else if (const auto* p3 = std::get_if<core::Pose3>(&s.extrinsic)) {
      if (config.mapper.dimension == 2) {
        // Planar maps need planar extrinsics; say so now, not at the first factor.
        auto planar = core::toPlanar(*p3, 1e-6);
        if (!planar.ok()) {
          return Status::Error(where(config, s.line) + "sensor '" + s.id +
                               "': a 2D map needs a planar extrinsic: " + planar.error());
        }
      }
      mapper.sensorFrames().setStatic(s.id, *p3);
    }
  }
  return Status::Ok();
}

// One dataset reader of the config, with the runner's reserved keys.
Result<std::unique_ptr<core::DatasetReader>> makeReader(const io::Config& config,
                                                        const core::PluginRegistry& registry,
                                                        const io::DatasetConfig& d,
                                                        const std::string& name) {
  core::ParameterMap reader_params = d.params;
  if (!d.path.empty()) reader_params.set("path", d.path.string(), d.line);
  reader_params.set("error_policy", std::string(io::orderPolicyName(d.error_policy)), d.line);
  auto reader = registry.createDatasetReader(d.type, name, reader_params);
  if (!reader.ok()) return Status::Error(where(config, d.line) + reader.error());
  return std::move(reader).value();
}

// The dataset, or with `datasets:` several, as one stream merged by stamp
// (core::MergedDatasetReader).
Result<std::unique_ptr<core::DatasetReader>> openDataset(const io::Config& config,
                                                         const core::PluginRegistry& registry) {
  auto reader = makeReader(config, registry, config.dataset, "dataset");
  if (!reader.ok() || config.extra_datasets.empty()) return reader;
  std::vector<std::unique_ptr<core::DatasetReader>> children;
  std::vector<std::string> names;
  children.push_back(std::move(reader).value());
  names.push_back("datasets[0] (" + config.dataset.type + ")");
  for (std::size_t k = 0; k < config.extra_datasets.size(); ++k) {
    const io::DatasetConfig& d = config.extra_datasets[k];
    const std::string name = "datasets[" + std::to_string(k + 1) + "]";
    auto child = makeReader(config, registry, d, name);
    if (!child.ok()) return child.status();
    children.push_back(std::move(child).value());
    names.push_back(name + " (" + d.type + ")");
  }
  auto merged = core::MergedDatasetReader::create(std::move(children), std::move(names));
  if (!merged.ok()) return Status::Error(where(config, config.dataset.line) + merged.error());
  return std::unique_ptr<core::DatasetReader>(std::move(merged).value());
}

// The read window, the memory budget and the span progress refers to.
Status configureReader(const io::Config& config, RunSetup& run) {
  if (Status s = run.reader->setOptions(config.dataset.readerOptions()); !s) {
    return Status::Error(where(config, config.dataset.line) + s.message());
  }
  const double budget_bytes = config.dataset.memory_budget_mb * 1024.0 * 1024.0;
  run.budget = std::make_shared<core::MemoryBudget>(
      budget_bytes > 0.0 ? static_cast<std::size_t>(budget_bytes) : core::MemoryBudget::kUnlimited);
  run.reader->setMemoryBudget(run.budget);
  if (const auto extent = run.reader->extent()) {
    core::TimeRange span = extent->span;
    const core::ReaderOptions ro = config.dataset.readerOptions();
    if (ro.mode == core::ReadMode::kTimeWindow) {
      span = core::TimeRange{std::max(span.start, ro.start), std::min(span.end, ro.end)};
    }
    if (span.start < span.end) run.extent = span;
  }
  return Status::Ok();
}

// Mapper on the Ceres backend, with the sensor extrinsics. With bounded
// history the mapper keeps the retired estimates itself, so the backend's
// own archive of them would be a second, growing copy.
Status createMapper(const io::Config& config, const std::vector<std::string>& dataset_sensors,
                    RunSetup& run) {
  core::BackendOptions backend_options = config.backend;
  if (core::Mapper::boundedHistory(config.mapper.history, backend_options.mode))
    backend_options.retain_marginalized_estimates = false;
  auto backend = backend::createCeresBackend(backend_options);
  if (!backend.ok()) return Status::Error(where(config, 0) + backend.error());
  auto mapper = core::Mapper::create(config.mapper, std::move(backend).value());
  if (!mapper.ok()) return Status::Error(where(config, 0) + mapper.error());
  run.mapper = std::move(mapper).value();
  if (Status s = addSensorFrames(config, *run.reader, *run.mapper); !s) return s;
  for (const io::SensorConfig& s : config.sensors) {
    if (std::find(dataset_sensors.begin(), dataset_sensors.end(), s.id) == dataset_sensors.end()) {
      runnerLogger().warn("{}sensor '{}' is not in the dataset (it has: {})", where(config, s.line),
                          s.id, join(dataset_sensors, ", "));
    }
  }
  return Status::Ok();
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

// Pose or measurement: as the config says, else as the registry knows the type.
Result<io::PluginConfig::Kind> inputPluginKind(const io::Config& config, const io::PluginConfig& p,
                                               const std::vector<std::string>& pose_types,
                                               const std::vector<std::string>& measurement_types) {
  if (p.kind != io::PluginConfig::Kind::kAuto) return p.kind;
  const bool is_pose = contains(pose_types, p.type);
  const bool is_measurement = contains(measurement_types, p.type);
  if (is_pose && is_measurement) {
    return Status::Error(where(config, p.line) + "plugin '" + p.name + "': type '" + p.type +
                         "' is both a pose and a measurement plugin; add 'kind: pose' or "
                         "'kind: measurement'");
  }
  if (!is_pose && !is_measurement) {
    std::vector<std::string> all = pose_types;
    all.insert(all.end(), measurement_types.begin(), measurement_types.end());
    const std::string guess = core::closestMatch(p.type, all);
    return Status::Error(where(config, p.line) + "plugin '" + p.name + "': unknown type '" +
                         p.type + "'" + (guess.empty() ? "" : "; did you mean '" + guess + "'?") +
                         " (pose plugins: " + join(pose_types, ", ") +
                         "; measurement plugins: " + join(measurement_types, ", ") + ")");
  }
  return is_pose ? io::PluginConfig::Kind::kPose : io::PluginConfig::Kind::kMeasurement;
}

// Creates the pose or measurement plugin `p`, adds it to the run and subscribes
// it to its sensors; returns them.
Result<std::vector<std::string>> addInputPlugin(const io::Config& config,
                                                const core::PluginRegistry& registry,
                                                const io::PluginConfig& p,
                                                io::PluginConfig::Kind kind, RunSetup& run) {
  const core::ParameterMap params = pluginParams(p, config);
  if (kind == io::PluginConfig::Kind::kPose) {
    auto made = registry.createPosePlugin(p.type, p.name, params);
    if (!made.ok()) return Status::Error(where(config, p.line) + made.error());
    std::shared_ptr<core::PosePlugin> plugin = std::move(made).value();
    std::vector<std::string> sensors = plugin->sensors();
    for (const std::string& s : sensors) {
      Subscribers& sub = run.subscribers[s];
      sub.pose.push_back(plugin.get());
      sub.needs_raw = true;
    }
    run.mapper->addPoseSource(plugin);
    run.pose_plugins.push_back(std::move(plugin));
    return sensors;
  }
  auto made = registry.createMeasurementPlugin(p.type, p.name, params);
  if (!made.ok()) return Status::Error(where(config, p.line) + made.error());
  std::shared_ptr<core::MeasurementPlugin> plugin = std::move(made).value();
  std::vector<std::string> sensors = plugin->sensors();
  if (sensors.empty()) {
    runnerLogger().warn("{}measurement plugin '{}' subscribes to no sensor", where(config, p.line),
                        p.name);
  }
  for (const std::string& s : sensors) {
    Subscribers& sub = run.subscribers[s];
    sub.measurement.push_back(plugin.get());
    if (plugin->needsRawData()) sub.needs_raw = sub.keep_until_factor = true;
  }
  run.measurement_plugins.push_back(std::move(plugin));
  return sensors;
}

// Pose and measurement plugins, and who receives which sensor; a sensor the
// dataset does not have is an error naming the plugin.
Status addInputPlugins(const io::Config& config, const core::PluginRegistry& registry,
                       const std::vector<std::string>& dataset_sensors, RunSetup& run) {
  const std::vector<std::string> pose_types = registry.posePluginTypes();
  const std::vector<std::string> measurement_types = registry.measurementPluginTypes();
  for (const io::PluginConfig& p : config.plugins) {
    auto kind = inputPluginKind(config, p, pose_types, measurement_types);
    if (!kind.ok()) return kind.status();
    auto sensors = addInputPlugin(config, registry, p, *kind, run);
    if (!sensors.ok()) return sensors.status();
    for (const std::string& s : *sensors) {
      if (contains(dataset_sensors, s)) continue;
      const std::string guess = core::closestMatch(s, dataset_sensors);
      return Status::Error(where(config, p.line) + "plugin '" + p.name +
                           "' subscribes to sensor '" + s + "', which the dataset does not have" +
                           (guess.empty() ? "" : "; did you mean '" + guess + "'?") +
                           " (it has: " + join(dataset_sensors, ", ") + ")");
    }
  }
  return Status::Ok();
}

// Outputs write into the output folder, which must exist before the first write.
Status addOutputs(const io::Config& config, const core::PluginRegistry& registry, RunSetup& run) {
  std::error_code ec;
  std::filesystem::create_directories(config.output.dir, ec);
  if (ec || !std::filesystem::is_directory(config.output.dir)) {
    return Status::Error("cannot create the output folder '" + config.output.dir.string() +
                         "': " + (ec ? ec.message() : "not a folder"));
  }
  for (const io::PluginConfig& p : config.output.plugins) {
    auto made = registry.createOutputPlugin(p.type, p.name, pluginParams(p, config));
    if (!made.ok()) return Status::Error(where(config, p.line) + made.error());
    run.mapper->addOutput(std::shared_ptr<core::OutputPlugin>(std::move(made).value()));
  }
  if (config.output.plugins.empty()) {
    runnerLogger().warn("{}no output plugins: the run will write nothing", where(config, 0));
  }
  return Status::Ok();
}

}  // namespace

Result<RunSetup> buildRun(const io::Config& config, const core::PluginRegistry& registry,
                          const RunControl& control) {
  RunSetup run;
  auto reader = openDataset(config, registry);
  if (!reader.ok()) return reader.status();
  run.reader = std::move(reader).value();
  if (Status s = configureReader(config, run); !s) return s;
  const std::vector<std::string> dataset_sensors = run.reader->sensors();
  if (Status s = createMapper(config, dataset_sensors, run); !s) return s;
  if (Status s = addInputPlugins(config, registry, dataset_sensors, run); !s) return s;
  if (Status s = addOutputs(config, registry, run); !s) return s;
  auto clock = core::PlaybackClock::create(config.clock, control.time_source);
  if (!clock.ok()) return Status::Error(where(config, 0) + "clock: " + clock.error());
  run.clock = std::move(clock).value();
  return run;
}

}  // namespace omnimapper::runner::detail
