// Small helpers shared by the built-in plugins' factories (private: not
// installed, included by plugin .cpp files only).
#pragma once

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/plugin/parameter_map.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/text_fields.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins::detail {

/// "a, b,c" -> {"a", "b", "c"} (blanks trimmed, empty items dropped).
using io::splitList;

/// "file:line" of an element for messages (its full location when it has no line).
inline std::string locationOf(const core::Element& e) {
  if (!e.location.path.empty() && e.location.line != core::ElementLocation::kUnset) {
    return e.location.path + ":" + std::to_string(e.location.line);
  }
  return e.location.toString();
}

/// A named logger ("plugin.<name>"), created on first use or reused when the
/// application registered it.
inline std::shared_ptr<spdlog::logger> logger(const std::string& name) {
  if (auto existing = spdlog::get(name)) return existing;
  try {
    return spdlog::stderr_color_mt(name);
  } catch (const spdlog::spdlog_ex&) {
    // Another thread registered it between get() and creation.
    return spdlog::get(name);
  }
}

/// The double `key` (default `fallback`) that must satisfy lo < v (or lo <= v with
/// `closed_low`) and v <= hi; the error names the key, its line and the range.
inline core::Result<double> getDoubleInRange(const core::ParameterMap& p, const std::string& key,
                                             double fallback, double lo, double hi,
                                             bool closed_low) {
  auto v = p.getDouble(key, fallback);
  if (!v.ok()) return v;
  const bool ok = (closed_low ? *v >= lo : *v > lo) && *v <= hi;
  if (!ok) {
    return core::Status::Error(p.describeKey(key) + ": " + std::to_string(*v) +
                               " is out of range " + (closed_low ? "[" : "(") + std::to_string(lo) +
                               ", " + std::to_string(hi) + "]");
  }
  return v;
}

/// The parameters every file-writing output plugin shares: `output_dir`
/// (default "."), `basename` (a plain file name, default the caller's value)
/// and `write_on_update` (default false).
inline core::Status readOutputFileParams(const core::ParameterMap& p,
                                         std::filesystem::path* output_dir, std::string* basename,
                                         bool* write_on_update) {
  auto dir = p.getString("output_dir", ".");
  if (!dir.ok()) return dir.status();
  auto base = p.getString("basename", *basename);
  if (!base.ok()) return base.status();
  if (base->empty() || base->find('/') != std::string::npos) {
    return core::Status::Error(p.describeKey("basename") +
                               ": must be a plain file name without '/'");
  }
  auto on_update = p.getBool("write_on_update", false);
  if (!on_update.ok()) return on_update.status();
  *output_dir = *dir;
  *basename = *base;
  *write_on_update = *on_update;
  return core::Status::Ok();
}

/// The two parameters the runner passes to every dataset reader: `path`
/// (required) and `error_policy` (fail | skip | reorder, default fail).
inline core::Status readDatasetParams(const core::ParameterMap& p, std::filesystem::path* path,
                                      io::OrderPolicy* policy) {
  auto text = p.getString("path");
  if (!text.ok()) return text.status();
  *path = *text;
  auto policy_text = p.getString("error_policy", "fail");
  if (!policy_text.ok()) return policy_text.status();
  auto parsed = io::parseOrderPolicy(*policy_text);
  if (!parsed.ok()) return core::Status::Error(p.describeKey("error_policy") + ": " + parsed.error());
  *policy = *parsed;
  return core::Status::Ok();
}

/// The registry factory of a plugin class P with
///   static Result<Options> optionsFrom(const core::ParameterMap&);
///   static Result<std::unique_ptr<P>> create(std::string name, const Options&);
/// handed to PluginRegistry::register*Plugin as a PluginFactory<Interface>.
template <typename Interface, typename P>
core::PluginFactory<Interface> factoryOf() {
  return [](const std::string& name,
            const core::ParameterMap& params) -> core::Result<std::unique_ptr<Interface>> {
    auto options = P::optionsFrom(params);
    if (!options.ok()) return options.status();
    auto plugin = P::create(name, *options);
    if (!plugin.ok()) return plugin.status();
    return std::unique_ptr<Interface>(std::move(plugin).value());
  };
}

}  // namespace omnimapper::plugins::detail
