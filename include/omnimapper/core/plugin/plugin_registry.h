// PluginRegistry: string-keyed factories for measurement, pose and output
// plugins and for dataset readers, so a YAML config can name them
// ("type: gps") and a user can add their own without editing OmniMapper
// (MOLA's module system).
//
// Registration is explicit: each plugin library exposes one function, e.g.
//   void registerGpsPlugin(core::PluginRegistry& r);
// which the application (or a user's program) calls before loading the
// config. There is no static self-registration (the linker drops unreferenced
// objects of static libraries) and no global registry: the application owns
// one PluginRegistry object.
//
// Factories receive the instance name and its parameters and return the
// plugin or an error naming the offending parameter (ParameterMap getters
// already do). A factory should reject unknown keys (ParamSchema::read does,
// or params.checkKnownKeys()) so misspelt parameters fail.
//
// Each type may come with its parameter table (ParamSchema::table()), so
// `omnimapper plugins --describe TYPE` documents it; types registered without
// one are listed, but have no table.
//
// Thread-safety: fill at start-up, then create; not synchronised.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/plugin/measurement_plugin.h"
#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/core/plugin/param_schema.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/pose_plugin.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::core {

template <typename T>
using PluginFactory =
    std::function<Result<std::unique_ptr<T>>(const std::string& name, const ParameterMap& params)>;

enum class PluginKind { kMeasurement, kPose, kOutput, kDatasetReader };
/// "measurement plugin", "pose plugin", "output plugin", "dataset reader".
const char* pluginKindName(PluginKind kind);
/// Every kind, in the order they are listed.
inline constexpr PluginKind kPluginKinds[] = {PluginKind::kMeasurement, PluginKind::kPose,
                                              PluginKind::kOutput, PluginKind::kDatasetReader};

class PluginRegistry {
 public:
  // Register a factory under a type name, optionally with the type's
  // parameter table. Error for an empty name, a null factory or a type name
  // already registered in the same category.
  Status registerMeasurementPlugin(const std::string& type,
                                   PluginFactory<MeasurementPlugin> factory,
                                   std::optional<ParamTable> params = std::nullopt);
  Status registerPosePlugin(const std::string& type, PluginFactory<PosePlugin> factory,
                            std::optional<ParamTable> params = std::nullopt);
  Status registerOutputPlugin(const std::string& type, PluginFactory<OutputPlugin> factory,
                              std::optional<ParamTable> params = std::nullopt);
  Status registerDatasetReader(const std::string& type, PluginFactory<DatasetReader> factory,
                               std::optional<ParamTable> params = std::nullopt);

  // Create an instance. An unknown type is an error that lists the known
  // types of that category; a factory error is passed through, prefixed with
  // the type and instance name. A factory returning null is an error.
  Result<std::unique_ptr<MeasurementPlugin>> createMeasurementPlugin(
      const std::string& type, const std::string& name, const ParameterMap& params) const;
  Result<std::unique_ptr<PosePlugin>> createPosePlugin(const std::string& type,
                                                       const std::string& name,
                                                       const ParameterMap& params) const;
  Result<std::unique_ptr<OutputPlugin>> createOutputPlugin(const std::string& type,
                                                           const std::string& name,
                                                           const ParameterMap& params) const;
  Result<std::unique_ptr<DatasetReader>> createDatasetReader(const std::string& type,
                                                             const std::string& name,
                                                             const ParameterMap& params) const;

  // Registered type names, sorted.
  std::vector<std::string> measurementPluginTypes() const;
  std::vector<std::string> posePluginTypes() const;
  std::vector<std::string> outputPluginTypes() const;
  std::vector<std::string> datasetReaderTypes() const;
  /// The registered types of one kind, sorted.
  std::vector<std::string> types(PluginKind kind) const;
  /// The parameter table registered with a type; null for an unknown type or
  /// one registered without a table.
  const ParamTable* parameters(PluginKind kind, const std::string& type) const;

 private:
  template <typename T>
  using Table = std::map<std::string, PluginFactory<T>>;
  template <typename T>
  Status addWithParams(Table<T>& table, PluginKind kind, const std::string& type,
                       PluginFactory<T> factory, std::optional<ParamTable> params);

  Table<MeasurementPlugin> measurement_;
  Table<PosePlugin> pose_;
  Table<OutputPlugin> output_;
  Table<DatasetReader> reader_;
  std::map<std::pair<PluginKind, std::string>, ParamTable> params_;
};

}  // namespace omnimapper::core
