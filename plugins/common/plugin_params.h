// Small helpers shared by the built-in plugins' factories (private: not
// installed, included by plugin .cpp files only).
#pragma once

#include <spdlog/spdlog.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/base/logger.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/element.h"
#include "omnimapper/core/graph/robust_kernel.h"
#include "omnimapper/core/plugin/param_schema.h"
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

/// The named logger `name` (core::namedLogger), kept for the dataset readers.
inline std::shared_ptr<spdlog::logger> logger(const std::string& name) {
  return core::namedLogger(name);
}

/// The double `key` (default `fallback`) that must satisfy lo < v (or lo <= v with
/// `closed_low`) and v <= hi; the error names the key, its line and the range.
/// For the dataset readers, whose parameters do not have a ParamSchema yet.
inline core::Result<double> getDoubleInRange(const core::ParameterMap& p, const std::string& key,
                                             double fallback, double lo, double hi,
                                             bool closed_low) {
  auto v = p.getDouble(key, fallback);
  if (!v.ok()) return v;
  const bool ok = (closed_low ? *v >= lo : *v > lo) && *v <= hi;
  if (!ok) {
    return core::Status::Error(p.describeKey(key) + ": " + core::formatNumber(*v) +
                               " is out of range " + (closed_low ? "[" : "(") +
                               core::formatNumber(lo) + ", " + core::formatNumber(hi) + "]");
  }
  return v;
}

/// Declares on `schema` the parameters every file-writing output plugin
/// shares: `output_dir` (reserved: the runner sets it from output.dir),
/// `basename` (a plain file name) and `write_on_update`. O has the members
/// output_dir (a path), basename and write_on_update.
template <typename O>
void addOutputFileParams(core::ParamSchema<O>& schema) {
  schema.path("output_dir", &O::output_dir,
              "folder of the files (reserved: set from `output.dir`)");
  typename core::ParamSchema<O>::Custom base;
  base.type = "string";
  base.range = "a file name without '/'";
  base.default_of = [](const O& o) { return o.basename; };
  base.read = [](const core::ParameterMap& p, const std::string& key, O& o) {
    auto v = p.getString(key);
    if (!v.ok()) return v.status();
    if (v->empty() || v->find('/') != std::string::npos) {
      return core::Status::Error(p.describeKey(key) + ": must be a plain file name without '/'");
    }
    o.basename = *v;
    return core::Status::Ok();
  };
  schema.custom("basename", base, "file name of the outputs, without extension");
  schema.flag("write_on_update", &O::write_on_update,
              "also write after every optimisation (not only at the end)");
}

/// A robust kernel parameter ("none", "huber:1.0", "cauchy:a", "geman_mcclure:a")
/// stored in the core::RobustKernel member `field`.
template <typename O>
typename core::ParamSchema<O>::Custom robustKernelParam(core::RobustKernel O::*field) {
  typename core::ParamSchema<O>::Custom spec;
  spec.type = "string";
  spec.range = "none, huber:a, cauchy:a, geman_mcclure:a (a in sigmas)";
  spec.default_of = [field](const O& o) { return (o.*field).toString(); };
  spec.read = [field](const core::ParameterMap& p, const std::string& key, O& o) {
    auto text = p.getString(key);
    if (!text.ok()) return text.status();
    auto kernel = core::RobustKernel::parse(*text);
    if (!kernel.ok()) return core::Status::Error(p.describeKey(key) + ": " + kernel.error());
    o.*field = *kernel;
    return core::Status::Ok();
  };
  return spec;
}

/// The two parameters the runner passes to every dataset reader: `path`
/// (required) and `error_policy` (fail | skip | reorder, default fail). The
/// reader's own keys are `reader_keys`: any other key is an error with a
/// did-you-mean hint.
inline core::Status readDatasetParams(const core::ParameterMap& p,
                                      std::vector<std::string> reader_keys,
                                      std::filesystem::path* path, io::OrderPolicy* policy) {
  reader_keys.insert(reader_keys.begin(), {"path", "error_policy"});
  if (core::Status s = p.checkKnownKeys(reader_keys); !s) return s;
  auto text = p.getString("path");
  if (!text.ok()) return text.status();
  *path = *text;
  auto policy_text = p.getString("error_policy", "fail");
  if (!policy_text.ok()) return policy_text.status();
  auto parsed = io::parseOrderPolicy(*policy_text);
  if (!parsed.ok())
    return core::Status::Error(p.describeKey("error_policy") + ": " + parsed.error());
  *policy = *parsed;
  return core::Status::Ok();
}

/// The parameter schema of options type O, declared by `declare(schema)` on
/// first use and kept (a function-local static, so initialisation is
/// thread-safe); `type` is the plugin type the errors and docs name.
template <typename O, typename Declare>
const core::ParamSchema<O>& schemaOnce(const char* type, Declare declare) {
  static const core::ParamSchema<O> schema = [&] {
    core::ParamSchema<O> s(type);
    declare(s);
    return s;
  }();
  return schema;
}

/// Reads `p` through `schema`, then `rules(options, p)` -- the rules that
/// involve two keys, whose error names the key a user would change -- then
/// Options::validate(), whose error is prefixed with where `p` came from.
template <typename O, typename Rules>
core::Result<O> readOptions(const core::ParamSchema<O>& schema, const core::ParameterMap& p,
                            Rules rules) {
  auto o = schema.read(p);
  if (!o.ok()) return o.status();
  if (core::Status s = rules(*o, p); !s) return s;
  if (core::Status s = o->validate(); !s)
    return core::Status::Error(p.context() + ": " + s.message());
  return o;
}

/// readOptions() for options without two-key rules.
template <typename O>
core::Result<O> readOptions(const core::ParamSchema<O>& schema, const core::ParameterMap& p) {
  return readOptions(schema, p,
                     [](const O&, const core::ParameterMap&) { return core::Status::Ok(); });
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

/// The registry factory of a plugin P with
///   static Result<std::unique_ptr<P>> create(std::string name, const core::ParameterMap&);
template <typename Interface, typename P>
core::PluginFactory<Interface> paramsFactoryOf() {
  return [](const std::string& name,
            const core::ParameterMap& params) -> core::Result<std::unique_ptr<Interface>> {
    auto plugin = P::create(name, params);
    if (!plugin.ok()) return plugin.status();
    return std::unique_ptr<Interface>(std::move(plugin).value());
  };
}

/// The registry factory of an output plugin P with
///   static Result<Options> optionsFrom(const core::ParameterMap&);
///   P(std::string name, Options options);
template <typename P>
core::PluginFactory<core::OutputPlugin> outputFactoryOf() {
  return [](const std::string& name,
            const core::ParameterMap& params) -> core::Result<std::unique_ptr<core::OutputPlugin>> {
    auto options = P::optionsFrom(params);
    if (!options.ok()) return options.status();
    return std::unique_ptr<core::OutputPlugin>(
        std::make_unique<P>(name, std::move(options).value()));
  };
}

/// The registry factory of a dataset reader: `parse` turns the config's
/// `dataset.params` into the reader's options (Result<Options>(const
/// core::ParameterMap&)), `open` opens the reader from them
/// (Result<std::unique_ptr<R>>(const Options&), R a core::DatasetReader);
/// its errors name the file.
template <typename Parse, typename Open>
core::PluginFactory<core::DatasetReader> readerFactory(Parse parse, Open open) {
  return [parse, open](const std::string& /*name*/, const core::ParameterMap& params)
             -> core::Result<std::unique_ptr<core::DatasetReader>> {
    auto options = parse(params);
    if (!options.ok()) return options.status();
    auto reader = open(*options);
    if (!reader.ok()) return reader.status();
    return std::unique_ptr<core::DatasetReader>(std::move(reader).value());
  };
}

}  // namespace omnimapper::plugins::detail
