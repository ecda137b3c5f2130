// The sections of the config file (private to src/io; see config.h).
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/io/config.h"
#include "yaml_map.h"

namespace omnimapper::io::detail {

/// The spellings of backend.linear_solver, read by SectionParser::backend and
/// written back by formatConfig.
inline constexpr core::EnumName<core::LinearSolver> kLinearSolverNames[] = {
    {core::LinearSolver::kSparseCholesky, "sparse_cholesky"},
    {core::LinearSolver::kDenseQR, "dense_qr"},
    {core::LinearSolver::kSparseSchur, "sparse_schur"}};

struct SectionParser {
  std::string file;                ///< for error messages
  std::filesystem::path base_dir;  ///< resolves relative dataset paths

  /// Reads every section of `top` into `config` (checkUnknown on `top` is the caller's).
  core::Status parse(YamlMap& top, Config& config) const;

  core::Status dataset(YamlMap& m, DatasetConfig& out) const;
  /// `datasets:`: the first entry into config.dataset, the rest into extra_datasets.
  core::Status datasets(YamlMap& top, const YAML::Node& list, Config& config) const;
  core::Status sensors(const YAML::Node& list, std::vector<SensorConfig>& out) const;
  core::Status plugins(const YAML::Node& list, const std::string& path, bool output,
                       std::vector<PluginConfig>& out) const;
  /// `plugin_modules:` a list of file paths (relative ones against base_dir).
  core::Status pluginModules(const YAML::Node& list, std::vector<PluginModuleConfig>& out) const;
  core::Status backend(YamlMap& m, core::BackendOptions& out) const;
  core::Status mapper(YamlMap& m, core::MapperOptions& out) const;
  core::Status clock(YamlMap& m, core::PlaybackOptions& out) const;
  core::Status output(YamlMap& m, OutputConfig& out) const;
  core::Status run(YamlMap& m, RunOptions& out) const;
  core::Status logging(YamlMap& m, LoggingConfig& out) const;

  /// The list sections (datasets, sensors, plugins): `list` must be a YAML
  /// sequence (and non-empty when `non_empty`), else "<path>: expected a
  /// [non-empty ]list of <what>, got ..." at its line. Each entry k must be a
  /// map, read as "<path>[k]" by `entry`; then its unknown keys are errors.
  core::Status eachListEntry(const YAML::Node& list, const std::string& path,
                             const std::string& what, bool non_empty,
                             const std::function<core::Status(std::size_t, YamlMap&)>& entry) const;

  /// Copies a plugin's `params` map into `out` (nested maps flatten to
  /// "a.b"; lists of numbers become lists of doubles, lists of names a
  /// comma-separated string), rejecting the keys in `reserved`.
  core::Status parameters(const YAML::Node& node, const std::string& path,
                          const std::string& prefix, const std::vector<std::string>& reserved,
                          core::ParameterMap& out) const;
};

}  // namespace omnimapper::io::detail
