// One function per config section. The ranges here are the ones documented
// in docs/config.md and in the option structs' headers; each value is checked
// where it is read so the error can name its line.
#include "config_sections.h"

#include <cmath>

#include "suggest.h"

namespace omnimapper::io::detail {

using core::Result;
using core::Status;

namespace {

#define OM_TRY(expr)               \
  do {                             \
    if (Status s_ = (expr); !s_) { \
      return s_;                   \
    }                              \
  } while (false)

int lineOf(const YAML::Node& n) {
  const YAML::Mark m = n.Mark();
  return (m.is_null() || m.line < 0) ? 0 : m.line + 1;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

// Reads an optional nested section into `fn`, then rejects its unknown keys.
template <typename Fn>
Status section(YamlMap& parent, const std::string& key, Fn fn) {
  auto m = parent.getMap(key);
  if (!m.ok()) return m.status();
  if (!m->has_value()) return Status::Ok();
  YamlMap& sub = **m;
  OM_TRY(fn(sub));
  return sub.checkUnknown();
}

// The list `v` = [x, y, z, qx, qy, qz, qw] of m's key `key` as a Pose3; the
// quaternion must have unit norm (within 1e-3).
Result<core::Pose3> pose3From(YamlMap& m, const std::string& key, const std::vector<double>& v) {
  const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
  if (std::abs(q.norm() - 1.0) > 1e-3) {
    return m.error(*m.find(key), key,
                   "quaternion (qx, qy, qz, qw) has norm " + std::to_string(q.norm()) +
                       ", expected 1 (within 1e-3)");
  }
  return core::Pose3(q, Eigen::Vector3d(v[0], v[1], v[2]));
}

}  // namespace

Status SectionParser::parse(YamlMap& top, Config& config) const {
  if (auto list = top.find("datasets")) {
    OM_TRY(datasets(top, *list, config));
  } else {
    OM_TRY(top.require("dataset"));
    OM_TRY(section(top, "dataset", [&](YamlMap& m) { return dataset(m, config.dataset); }));
  }
  if (auto n = top.find("sensors")) OM_TRY(sensors(*n, config.sensors));
  if (auto n = top.find("plugins")) OM_TRY(plugins(*n, "plugins", false, config.plugins));
  if (auto n = top.find("plugin_modules")) OM_TRY(pluginModules(*n, config.plugin_modules));
  OM_TRY(section(top, "backend", [&](YamlMap& m) { return backend(m, config.backend); }));
  OM_TRY(section(top, "mapper", [&](YamlMap& m) { return mapper(m, config.mapper); }));
  OM_TRY(section(top, "clock", [&](YamlMap& m) { return clock(m, config.clock); }));
  OM_TRY(section(top, "output", [&](YamlMap& m) { return output(m, config.output); }));
  OM_TRY(section(top, "run", [&](YamlMap& m) { return run(m, config.run); }));
  OM_TRY(section(top, "logging", [&](YamlMap& m) { return logging(m, config.logging); }));
  return Status::Ok();
}

Status SectionParser::datasets(YamlMap& top, const YAML::Node& list, Config& config) const {
  if (auto single = top.find("dataset")) {
    return top.error(*single, "dataset",
                     "give either 'dataset' or 'datasets' (a list whose first entry is the main "
                     "dataset), not both");
  }
  return eachListEntry(
      list, "datasets", "{type, path, params}", true, [&](std::size_t k, YamlMap& m) -> Status {
        DatasetConfig d;
        OM_TRY(dataset(m, d));
        if (k > 0) {
          // The merged stream has one mode, window and budget: the first's.
          for (const char* key : {"mode", "start", "end", "lazy", "memory_budget_mb"}) {
            if (auto n = m.find(key)) {
              return m.error(*n, key,
                             "only datasets[0] sets the stream's mode, window, lazy and "
                             "memory_budget_mb (they apply to the merged stream)");
            }
          }
        }
        d.params = core::ParameterMap("datasets[" + std::to_string(k) + "].params");
        if (auto n = m.find("params")) {
          OM_TRY(parameters(*n, m.keyPath("params"), "", {"path", "error_policy"}, d.params));
        }
        if (k == 0) {
          config.dataset = std::move(d);
        } else {
          config.extra_datasets.push_back(std::move(d));
        }
        return Status::Ok();
      });
}

Status SectionParser::eachListEntry(
    const YAML::Node& list, const std::string& path, const std::string& what, bool non_empty,
    const std::function<Status(std::size_t, YamlMap&)>& entry) const {
  if (!list.IsSequence() || (non_empty && list.size() == 0)) {
    return Status::Error(where(file, list) + path + ": expected a " +
                         (non_empty ? "non-empty " : "") + "list of " + what + ", got " +
                         describeNode(list));
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    auto m = YamlMap::make(file, list[k], path + "[" + std::to_string(k) + "]");
    if (!m.ok()) return m.status();
    OM_TRY(entry(k, *m));
    OM_TRY(m->checkUnknown());
  }
  return Status::Ok();
}

Status SectionParser::dataset(YamlMap& m, DatasetConfig& out) const {
  out.line = m.line();
  OM_TRY(m.getRequiredString("type", out.type));
  std::string path;
  OM_TRY(m.getString("path", path));
  if (!path.empty()) {
    out.path = path;
    if (out.path.is_relative() && !base_dir.empty()) out.path = base_dir / out.path;
    out.path = out.path.lexically_normal();
  }
  std::string mode = "stream";
  OM_TRY(m.getChoice("mode", mode, {"stream", "window", "time_window"}));
  out.mode = mode == "stream" ? core::ReadMode::kStream : core::ReadMode::kTimeWindow;
  OM_TRY(m.getOptionalDouble("start", out.start_s, Range::openLow(-kInf, kInf)));
  OM_TRY(m.getOptionalDouble("end", out.end_s, Range::openLow(-kInf, kInf)));
  if (out.mode == core::ReadMode::kStream) {
    for (const char* key : {"start", "end"}) {
      if (auto n = m.find(key)) {
        return m.error(*n, key, "only used with 'mode: window' (the mode is stream)");
      }
    }
  }
  if (out.start_s && out.end_s && *out.end_s < *out.start_s) {
    return m.error(*m.find("end"), "end",
                   "window end " + std::to_string(*out.end_s) + " s is before start " +
                       std::to_string(*out.start_s) + " s");
  }
  std::string policy = "fail";
  OM_TRY(m.getChoice("error_policy", policy, {"fail", "skip", "reorder"}));
  out.error_policy = *parseOrderPolicy(policy);
  OM_TRY(m.getBool("lazy", out.lazy));
  OM_TRY(m.getDouble("memory_budget_mb", out.memory_budget_mb, Range::closed(0.0, 1e9)));
  out.params = core::ParameterMap("dataset.params");
  if (auto n = m.find("params")) {
    OM_TRY(parameters(*n, m.keyPath("params"), "", {"path", "error_policy"}, out.params));
  }
  return Status::Ok();
}

Status SectionParser::pluginModules(const YAML::Node& list,
                                    std::vector<PluginModuleConfig>& out) const {
  if (list.IsNull()) return Status::Ok();
  if (!list.IsSequence()) {
    return Status::Error(where(file, list) +
                         "plugin_modules: expected a list of plugin module files (.so), got " +
                         describeNode(list));
  }
  for (std::size_t k = 0; k < list.size(); ++k) {
    const YAML::Node item = list[k];
    const std::string key = "plugin_modules[" + std::to_string(k) + "]";
    if (!item.IsScalar() || item.Scalar().empty()) {
      return Status::Error(where(file, item) + key +
                           ": expected the path of a plugin module file (.so), got " +
                           describeNode(item));
    }
    PluginModuleConfig m;
    m.path = item.Scalar();
    if (m.path.is_relative() && !base_dir.empty()) m.path = base_dir / m.path;
    m.line = lineOf(item);
    out.push_back(std::move(m));
  }
  return Status::Ok();
}

Status SectionParser::sensors(const YAML::Node& list, std::vector<SensorConfig>& out) const {
  if (list.IsNull()) return Status::Ok();
  return eachListEntry(
      list, "sensors", "{id, frame, extrinsic}", false, [&](std::size_t k, YamlMap& m) -> Status {
        SensorConfig s;
        s.line = lineOf(list[k]);
        OM_TRY(m.getRequiredString("id", s.id));
        s.frame = s.id;
        OM_TRY(m.getString("frame", s.frame));
        std::vector<double> e;
        OM_TRY(m.getDoubleList("extrinsic", e, {3, 7}));
        if (e.size() == 3) {
          s.extrinsic = core::Pose2(e[0], e[1], e[2]);
        } else if (e.size() == 7) {
          auto pose = pose3From(m, "extrinsic", e);
          if (!pose.ok()) return pose.status();
          s.extrinsic = *pose;
        }
        for (const SensorConfig& other : out) {
          if (other.id == s.id) {
            return m.error(
                *m.find("id"), "id",
                "sensor '" + s.id + "' is already listed at line " + std::to_string(other.line));
          }
        }
        out.push_back(std::move(s));
        return Status::Ok();
      });
}

Status SectionParser::plugins(const YAML::Node& list, const std::string& path, bool output,
                              std::vector<PluginConfig>& out) const {
  if (list.IsNull()) return Status::Ok();
  return eachListEntry(
      list, path, "{type, name, params}", false, [&](std::size_t k, YamlMap& m) -> Status {
        PluginConfig p;
        p.line = lineOf(list[k]);
        OM_TRY(m.getRequiredString("type", p.type));
        p.name = p.type;
        OM_TRY(m.getNonEmptyString("name", p.name));
        for (const PluginConfig& other : out) {
          if (other.name == p.name) {
            const YAML::Node at = m.find("name").value_or(list[k]);
            return m.error(at, "name",
                           "plugin name '" + p.name + "' is already used at line " +
                               std::to_string(other.line) + "; give each instance its own name");
          }
        }
        if (output) {
          p.kind = PluginConfig::Kind::kOutput;
        } else {
          std::string kind = "auto";
          OM_TRY(m.getChoice("kind", kind, {"auto", "pose", "measurement"}));
          p.kind = kind == "pose"          ? PluginConfig::Kind::kPose
                   : kind == "measurement" ? PluginConfig::Kind::kMeasurement
                                           : PluginConfig::Kind::kAuto;
          OM_TRY(m.getStringList("sensors", p.sensors));
        }
        p.params = core::ParameterMap(path + "." + p.name + ".params");
        if (auto n = m.find("params")) {
          const std::vector<std::string> reserved =
              output ? std::vector<std::string>{"output_dir"} : std::vector<std::string>{"sensors"};
          OM_TRY(parameters(*n, m.keyPath("params"), "", reserved, p.params));
        }
        out.push_back(std::move(p));
        return Status::Ok();
      });
}

Status SectionParser::parameters(const YAML::Node& node, const std::string& path,
                                 const std::string& prefix,
                                 const std::vector<std::string>& reserved,
                                 core::ParameterMap& out) const {
  auto m = YamlMap::make(file, node, path);
  if (!m.ok()) return m.status();
  if (node.IsNull()) return Status::Ok();
  for (auto it = node.begin(); it != node.end(); ++it) {
    const std::string key = prefix + it->first.Scalar();
    const YAML::Node v = it->second;
    const std::string at = path + "." + it->first.Scalar();
    const int line = lineOf(v);
    for (const std::string& r : reserved) {
      if (key != r) continue;
      const std::string how = r == "sensors"      ? "use the entry's own 'sensors' key"
                              : r == "output_dir" ? "it is output.dir"
                              : r == "path"       ? "it is dataset.path"
                                                  : "it is dataset.error_policy";
      return Status::Error(where(file, it->first) + at +
                           ": reserved parameter, set by the runner (" + how + ")");
    }
    if (v.IsMap()) {
      OM_TRY(parameters(v, at, key + ".", reserved, out));
      continue;
    }
    if (v.IsSequence()) {
      std::vector<double> numbers;
      std::vector<std::string> names;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const YAML::Node item = v[k];
        const Scalar s = item.IsScalar() ? classifyScalar(item) : Scalar{};
        if (!item.IsScalar() || s.kind == Scalar::Kind::kNull) {
          return Status::Error(where(file, item) + at + "[" + std::to_string(k) +
                               "]: expected a number or a name, got " + describeNode(item));
        }
        if (s.kind == Scalar::Kind::kInt || s.kind == Scalar::Kind::kDouble) {
          numbers.push_back(s.d);
        } else {
          names.push_back(s.text);
        }
      }
      if (!numbers.empty() && !names.empty()) {
        return Status::Error(where(file, v) + at + ": a list must hold only numbers or only names");
      }
      if (!names.empty()) {
        out.set(key, joinNames(names, ","), line);  // lists of names: "a,b,c"
      } else {
        out.set(key, std::move(numbers), line);
      }
      continue;
    }
    const Scalar s = classifyScalar(v);
    switch (s.kind) {
      case Scalar::Kind::kNull:
        return Status::Error(where(file, it->first) + at + ": no value given");
      case Scalar::Kind::kBool:
        out.set(key, s.b, line);
        break;
      case Scalar::Kind::kInt:
        out.set(key, s.i, line);
        break;
      case Scalar::Kind::kDouble:
        out.set(key, s.d, line);
        break;
      case Scalar::Kind::kString:
        out.set(key, s.text, line);
        break;
    }
  }
  return Status::Ok();
}

Status SectionParser::backend(YamlMap& m, core::BackendOptions& out) const {
  std::string mode = core::toString(out.mode);
  OM_TRY(m.getChoice("mode", mode, {"batch", "sliding", "fixed_lag"}));
  out.mode = *core::parseBackendMode(mode);
  std::string solver = core::toString(out.solver);
  OM_TRY(m.getChoice("solver", solver, {"levenberg_marquardt", "lm", "dogleg"}));
  out.solver = *core::parseSolverType(solver);
  std::string linear = core::enumName(kLinearSolverNames, out.linear_solver);
  OM_TRY(m.getChoice("linear_solver", linear, core::canonicalNames(kLinearSolverNames)));
  out.linear_solver = *core::parseEnum(kLinearSolverNames, linear, "linear solver");
  OM_TRY(m.getInt("max_iterations", out.max_iterations, 1, 10000));
  OM_TRY(m.getInt("max_iterations_per_update", out.max_iterations_per_update, 1, 1000));
  OM_TRY(m.getDouble("initial_trust_region_radius", out.initial_trust_region_radius,
                     Range::openLow(0.0, 1e16)));
  const Range unit_open{0.0, 1.0, true, true};
  OM_TRY(m.getDouble("function_tolerance", out.function_tolerance, unit_open));
  OM_TRY(m.getDouble("parameter_tolerance", out.parameter_tolerance, unit_open));
  OM_TRY(m.getDouble("gradient_tolerance", out.gradient_tolerance, unit_open));
  OM_TRY(m.getInt("num_threads", out.num_threads, 1, 64));
  OM_TRY(m.getInt("window_size", out.window_size, 1, 1000000));
  OM_TRY(m.getDouble("relinearize_threshold", out.relinearize_threshold, Range::above(0.0)));
  OM_TRY(m.getBool("activate_loop_span", out.activate_loop_span));
  OM_TRY(m.getDouble("loop_span_chi2_per_dim", out.loop_span_chi2_per_dim, Range::atLeast(0.0)));
  OM_TRY(m.getInt("batch_every", out.batch_every, 0, 1000000000));
  OM_TRY(m.getDouble("auto_batch_tolerance", out.auto_batch_tolerance, Range::atLeast(0.0)));
  OM_TRY(m.getInt("lag", out.lag, 2, 10000000));
  OM_TRY(m.getBool("retain_marginalized_estimates", out.retain_marginalized_estimates));
  if (Status s = out.validate(); !s) return m.error(m.node(), "", s.message());
  return Status::Ok();
}

Status SectionParser::mapper(YamlMap& m, core::MapperOptions& out) const {
  OM_TRY(m.getInt("dimension", out.dimension, 2, 3));
  OM_TRY(m.getDouble("commit_delay", out.commit_delay_s, Range::closed(0.0, 1e6)));
  double tolerance_s = static_cast<double>(out.time_tolerance_ns) * 1e-9;
  OM_TRY(m.getDouble("time_tolerance", tolerance_s, Range::closed(0.0, 1000.0)));
  out.time_tolerance_ns = static_cast<std::int64_t>(std::llround(tolerance_s * 1e9));
  OM_TRY(m.getDouble("max_source_wait", out.max_source_wait_s, Range::closed(0.0, 1e6)));
  OM_TRY(section(m, "null_motion", [&](YamlMap& n) {
    OM_TRY(n.getDouble("sigma_translation", out.null_motion_sigma_translation,
                       Range::openLow(0.0, 1e6)));
    return n.getDouble("sigma_rotation", out.null_motion_sigma_rotation, Range::openLow(0.0, 1e6));
  }));
  OM_TRY(section(m, "anchor", [&](YamlMap& a) {
    std::string mode = core::toString(out.anchor);
    OM_TRY(a.getChoice("mode", mode, {"prior", "constant", "none"}));
    out.anchor = *core::parseAnchorMode(mode);
    OM_TRY(
        a.getDouble("sigma_translation", out.anchor_sigma_translation, Range::openLow(0.0, 1e6)));
    return a.getDouble("sigma_rotation", out.anchor_sigma_rotation, Range::openLow(0.0, 1e6));
  }));
  std::vector<double> pose;
  const std::size_t want = out.dimension == 2 ? 3 : 7;
  OM_TRY(m.getDoubleList("initial_pose", pose, {want}));
  if (!pose.empty()) {
    if (out.dimension == 2) {
      out.initial_pose2 = core::Pose2(pose[0], pose[1], pose[2]);
    } else {
      auto initial = pose3From(m, "initial_pose", pose);
      if (!initial.ok()) return initial.status();
      out.initial_pose3 = *initial;
    }
  }
  OM_TRY(m.getBool("optimize_on_commit", out.optimize_on_commit));
  OM_TRY(m.getBool("batch_on_finish", out.batch_on_finish));
  std::string history = core::toString(out.history);
  OM_TRY(m.getChoice("history", history, {"auto", "full", "bounded"}));
  out.history = *core::parseHistoryMode(history);
  if (Status s = out.validate(); !s) return m.error(m.node(), "", s.message());
  return Status::Ok();
}

Status SectionParser::clock(YamlMap& m, core::PlaybackOptions& out) const {
  OM_TRY(m.getDouble("rate", out.rate, Range::openLow(0.0, 1e6)));
  OM_TRY(m.getBool("as_fast_as_possible", out.as_fast_as_possible));
  OM_TRY(m.getDouble("start_offset", out.start_offset_s, Range::atLeast(0.0)));
  OM_TRY(m.getDouble("max_sleep", out.max_sleep_s, Range::openLow(0.0, 10.0)));
  if (Status s = out.validate(); !s) return m.error(m.node(), "", s.message());
  return Status::Ok();
}

Status SectionParser::output(YamlMap& m, OutputConfig& out) const {
  std::string dir = out.dir.string();
  OM_TRY(m.getNonEmptyString("dir", dir));
  out.dir = dir;
  OM_TRY(m.getBool("report", out.report));
  if (auto n = m.find("plugins")) OM_TRY(plugins(*n, m.keyPath("plugins"), true, out.plugins));
  return Status::Ok();
}

Status SectionParser::run(YamlMap& m, RunOptions& out) const {
  OM_TRY(m.getDouble("commit_period", out.commit_period_s, Range::closed(0.0, 1e6)));
  std::string policy = elementErrorPolicyName(out.element_errors);
  OM_TRY(m.getChoice("element_errors", policy, {"fail", "skip"}));
  out.element_errors = *parseElementErrorPolicy(policy);
  return Status::Ok();
}

Status SectionParser::logging(YamlMap& m, LoggingConfig& out) const {
  return m.getChoice("level", out.level,
                     {"trace", "debug", "info", "warn", "error", "critical", "off"});
}

}  // namespace omnimapper::io::detail
