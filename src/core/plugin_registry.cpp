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

Status PluginRegistry::registerMeasurementPlugin(const std::string& type,
                                                 PluginFactory<MeasurementPlugin> factory) {
  return add(measurement_, "measurement plugin", type, std::move(factory));
}
Status PluginRegistry::registerPosePlugin(const std::string& type,
                                          PluginFactory<PosePlugin> factory) {
  return add(pose_, "pose plugin", type, std::move(factory));
}
Status PluginRegistry::registerOutputPlugin(const std::string& type,
                                            PluginFactory<OutputPlugin> factory) {
  return add(output_, "output plugin", type, std::move(factory));
}
Status PluginRegistry::registerDatasetReader(const std::string& type,
                                             PluginFactory<DatasetReader> factory) {
  return add(reader_, "dataset reader", type, std::move(factory));
}

Result<std::unique_ptr<MeasurementPlugin>> PluginRegistry::createMeasurementPlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(measurement_, "measurement plugin", type, name, params);
}
Result<std::unique_ptr<PosePlugin>> PluginRegistry::createPosePlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(pose_, "pose plugin", type, name, params);
}
Result<std::unique_ptr<OutputPlugin>> PluginRegistry::createOutputPlugin(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(output_, "output plugin", type, name, params);
}
Result<std::unique_ptr<DatasetReader>> PluginRegistry::createDatasetReader(
    const std::string& type, const std::string& name, const ParameterMap& params) const {
  return create(reader_, "dataset reader", type, name, params);
}

std::vector<std::string> PluginRegistry::measurementPluginTypes() const {
  return names(measurement_);
}
std::vector<std::string> PluginRegistry::posePluginTypes() const { return names(pose_); }
std::vector<std::string> PluginRegistry::outputPluginTypes() const { return names(output_); }
std::vector<std::string> PluginRegistry::datasetReaderTypes() const { return names(reader_); }

}  // namespace omnimapper::core
