#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::core {

namespace {

template <typename T>
Status add(std::map<std::string, PluginFactory<T>>& table, const char* category,
           const std::string& type, PluginFactory<T> factory) {
  if (type.empty()) return Status::Error(std::string("empty ") + category + " type name");
  if (!factory) return Status::Error(std::string(category) + " '" + type + "': null factory");
  if (!table.emplace(type, std::move(factory)).second) {
    return Status::Error(std::string(category) + " '" + type + "' is already registered");
  }
  return Status::Ok();
}

template <typename T>
std::vector<std::string> names(const std::map<std::string, PluginFactory<T>>& table) {
  std::vector<std::string> out;
  out.reserve(table.size());
  for (const auto& [name, f] : table) out.push_back(name);  // std::map: already sorted
  return out;
}

template <typename T>
Result<std::unique_ptr<T>> create(const std::map<std::string, PluginFactory<T>>& table,
                                  const char* category, const std::string& type,
                                  const std::string& name, const ParameterMap& params) {
  auto it = table.find(type);
  if (it == table.end()) {
    std::string msg = std::string("unknown ") + category + " type '" + type + "'";
    if (!name.empty()) msg += " (for '" + name + "')";
    msg += "; known types:";
    if (table.empty()) msg += " (none registered)";
    for (const auto& [known, f] : table) msg += " " + known;
    return Status::Error(msg);
  }
  Result<std::unique_ptr<T>> made = it->second(name, params);
  if (!made.ok()) {
    return Status::Error(std::string(category) + " '" + name + "' (type " + type +
                         "): " + made.error());
  }
  if (!*made) {
    return Status::Error(std::string(category) + " '" + name + "' (type " + type +
                         "): the factory returned no object");
  }
  return made;
}

}  // namespace

const char* pluginKindName(PluginKind kind) {
  static constexpr const char* kNames[] = {"measurement plugin", "pose plugin", "output plugin",
                                           "dataset reader"};  // PluginKind order
  return kNames[static_cast<int>(kind)];
}

template <typename T>
Status PluginRegistry::addWithParams(std::map<std::string, PluginFactory<T>>& table,
                                     PluginKind kind, const std::string& type,
                                     PluginFactory<T> factory, std::optional<ParamTable> params) {
  if (Status s = add(table, pluginKindName(kind), type, std::move(factory)); !s) return s;
  if (params) params_[{kind, type}] = std::move(*params);
  return Status::Ok();
}

Status PluginRegistry::registerMeasurementPlugin(const std::string& type,
                                                 PluginFactory<MeasurementPlugin> factory,
                                                 std::optional<ParamTable> params) {
  return addWithParams(measurement_, PluginKind::kMeasurement, type, std::move(factory),
                       std::move(params));
}
Status PluginRegistry::registerPosePlugin(const std::string& type,
                                          PluginFactory<PosePlugin> factory,
                                          std::optional<ParamTable> params) {
  return addWithParams(pose_, PluginKind::kPose, type, std::move(factory), std::move(params));
}
Status PluginRegistry::registerOutputPlugin(const std::string& type,
                                            PluginFactory<OutputPlugin> factory,
                                            std::optional<ParamTable> params) {
  return addWithParams(output_, PluginKind::kOutput, type, std::move(factory), std::move(params));
}
Status PluginRegistry::registerDatasetReader(const std::string& type,
                                             PluginFactory<DatasetReader> factory,
                                             std::optional<ParamTable> params) {
  return addWithParams(reader_, PluginKind::kDatasetReader, type, std::move(factory),
                       std::move(params));
}

Result<std::unique_ptr<MeasurementPlugin>> PluginRegistry::createMeasurementPlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(measurement_, pluginKindName(PluginKind::kMeasurement), type, name, params);
}
Result<std::unique_ptr<PosePlugin>> PluginRegistry::createPosePlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(pose_, pluginKindName(PluginKind::kPose), type, name, params);
}
Result<std::unique_ptr<OutputPlugin>> PluginRegistry::createOutputPlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(output_, pluginKindName(PluginKind::kOutput), type, name, params);
}
Result<std::unique_ptr<DatasetReader>> PluginRegistry::createDatasetReader(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(reader_, pluginKindName(PluginKind::kDatasetReader), type, name, params);
}

std::vector<std::string> PluginRegistry::measurementPluginTypes() const {
  return names(measurement_);
}
std::vector<std::string> PluginRegistry::posePluginTypes() const { return names(pose_); }
std::vector<std::string> PluginRegistry::outputPluginTypes() const { return names(output_); }
std::vector<std::string> PluginRegistry::datasetReaderTypes() const { return names(reader_); }

std::vector<std::string> PluginRegistry::types(PluginKind kind) const {
  switch (kind) {
    case PluginKind::kMeasurement:
      return measurementPluginTypes();
    case PluginKind::kPose:
      return posePluginTypes();
    case PluginKind::kOutput:
      return outputPluginTypes();
    case PluginKind::kDatasetReader:
      break;
  }
  return datasetReaderTypes();
}

const ParamTable* PluginRegistry::parameters(PluginKind kind, const std::string& type) const {
  auto it = params_.find({kind, type});
  return it == params_.end() ? nullptr : &it->second;
}

}  // namespace omnimapper::core
