// The config file: reading, YAML syntax errors, the top level and the
// cross-checks. The sections are parsed in config_sections.cpp.
#include "omnimapper/io/config.h"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "config_sections.h"
#include "omnimapper/core/base/enum_names.h"
#include "yaml_map.h"

namespace omnimapper::io {

using core::Result;
using core::Status;

core::ReaderOptions DatasetConfig::readerOptions() const {
  core::ReaderOptions o;
  o.mode = mode;
  o.load_raw = !lazy;
  if (mode == core::ReadMode::kTimeWindow) {
    o.start = start_s ? core::Timestamp::fromSeconds(*start_s)
                      : core::Timestamp(std::numeric_limits<std::int64_t>::min());
    o.end = end_s ? core::Timestamp::fromSeconds(*end_s)
                  : core::Timestamp(std::numeric_limits<std::int64_t>::max());
  }
  return o;
}

namespace {
constexpr core::EnumName<ElementErrorPolicy> kElementErrorNames[] = {
    {ElementErrorPolicy::kFail, "fail"}, {ElementErrorPolicy::kSkip, "skip"}};
}  // namespace

const char* elementErrorPolicyName(ElementErrorPolicy policy) {
  return core::enumName(kElementErrorNames, policy);
}

Result<ElementErrorPolicy> parseElementErrorPolicy(const std::string& text) {
  return core::parseEnum(kElementErrorNames, text, "element error policy");
}

Status Config::validate() const {
  if (dataset.type.empty()) return Status::Error("dataset.type: missing");
  if (dataset.mode == core::ReadMode::kTimeWindow && dataset.start_s && dataset.end_s &&
      *dataset.end_s < *dataset.start_s) {
    return Status::Error("dataset: window end " + std::to_string(*dataset.end_s) +
                         " s is before start " + std::to_string(*dataset.start_s) + " s");
  }
  if (!(dataset.memory_budget_mb >= 0.0)) {
    return Status::Error("dataset.memory_budget_mb must be >= 0");
  }
  if (Status s = dataset.readerOptions().validate(); !s) return s;
  for (std::size_t k = 0; k < extra_datasets.size(); ++k) {
    if (extra_datasets[k].type.empty()) {
      return Status::Error("datasets[" + std::to_string(k + 1) + "].type: missing");
    }
  }
  if (Status s = backend.validate(); !s) return s;
  if (Status s = mapper.validate(); !s) return s;
  if (Status s = clock.validate(); !s) return Status::Error("clock: " + s.message());
  if (!(run.commit_period_s >= 0.0)) return Status::Error("run.commit_period must be >= 0");
  std::set<std::string> names;
  for (const auto* list : {&plugins, &output.plugins}) {
    for (const PluginConfig& p : *list) {
      if (p.type.empty()) return Status::Error("plugin '" + p.name + "': empty type");
      if (!names.insert(p.name).second) {
        return Status::Error("plugin name '" + p.name + "' is used twice (line " +
                             std::to_string(p.line) + "); names must be unique");
      }
    }
  }
  std::set<std::string> sensor_ids;
  for (const SensorConfig& s : sensors) {
    if (!sensor_ids.insert(s.id).second) {
      return Status::Error("sensor id '" + s.id + "' is listed twice (line " +
                           std::to_string(s.line) + ")");
    }
  }
  return Status::Ok();
}

Result<Config> parseConfig(const std::string& text, const std::string& name,
                           const std::filesystem::path& base_dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    // yaml-cpp's only failure mode is an exception; it stops here.
    return Status::Error(name + ":" + std::to_string(e.mark.line + 1) + ":" +
                         std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull()) {
    return Status::Error(name + ": the config is empty (expected at least a 'dataset' section)");
  }
  auto top = detail::YamlMap::make(name, root, "");
  if (!top.ok()) return top.status();

  Config config;
  detail::SectionParser parser{name, base_dir};
  if (Status s = parser.parse(*top, config); !s) return s;
  if (Status s = top->checkUnknown(); !s) return s;
  // A last net for cross-field rules (the per-key checks above already name lines).
  if (Status s = config.validate(); !s) return Status::Error(name + ": " + s.message());
  return config;
}

Result<Config> loadConfig(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::error_code ec;
    const bool exists = std::filesystem::exists(path, ec);
    return Status::Error("cannot read config '" + path.string() +
                         "': " + (exists ? "permission denied or not a file" : "no such file"));
  }
  if (std::filesystem::is_directory(path)) {
    return Status::Error("cannot read config '" + path.string() + "': it is a directory");
  }
  std::ostringstream text;
  text << in.rdbuf();
  std::filesystem::path base = path.parent_path();
  if (base.empty()) base = ".";
  auto config = parseConfig(text.str(), path.string(), base);
  if (!config.ok()) return config;
  config->file = path;
  return config;
}

}  // namespace omnimapper::io
