// formatConfig: a Config back to YAML text, the inverse of parseConfig for
// every setting (what a run saves as OUT/config.yaml). Written by hand rather
// than through yaml-cpp's emitter so the layout reads like the hand-written
// configs in configs/ (one section per block, flow maps for plugin params).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <variant>

#include "config_sections.h"
#include "omnimapper/core/graph/high_level_graph.h"
#include "omnimapper/io/config.h"

namespace omnimapper::io {

namespace {

// A YAML double-quoted scalar: quoted values always read back as strings
// (docs/config.md), and JSON's escapes are valid YAML escapes.
std::string quoted(const std::string& s) { return "\"" + core::jsonEscape(s) + "\""; }

// The shortest decimal text that reads back to the same double, always with
// a '.' or an exponent so that a plugin parameter stays a real (an integral
// text would read back as an integer).
std::string real(double v) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  char buf[40];
  for (int digits = 15; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  std::string s = buf;
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string boolean(bool b) { return b ? "true" : "false"; }

std::string list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t k = 0; k < v.size(); ++k) out += (k ? ", " : "") + real(v[k]);
  return out + "]";
}

std::string value(const core::ParameterValue& v) {
  struct Visitor {
    std::string operator()(bool b) const { return boolean(b); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(double d) const { return real(d); }
    std::string operator()(const std::string& s) const { return quoted(s); }
    std::string operator()(const std::vector<double>& l) const { return list(l); }
  };
  return std::visit(Visitor{}, v);
}

// The parser flattens nested maps to dotted keys ({noise: {a: 1}} is
// "noise.a") and reads a quoted dotted key as that same key, so the flat map
// is written as it is.
std::string params(const core::ParameterMap& p) {
  std::string out = "{";
  bool first = true;
  for (const std::string& key : p.keys()) {
    out += (first ? "" : ", ") + quoted(key) + ": " + value(*p.find(key));
    first = false;
  }
  return out + "}";
}

std::vector<double> poseList(const core::Pose3& p) {
  const Eigen::Vector3d& t = p.translation();
  const Eigen::Quaterniond& q = p.rotation();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

void plugin(std::ostream& os, const PluginConfig& p) {
  os << "  - type: " << quoted(p.type) << "\n    name: " << quoted(p.name) << "\n";
  if (p.kind == PluginConfig::Kind::kPose) os << "    kind: pose\n";
  if (p.kind == PluginConfig::Kind::kMeasurement) os << "    kind: measurement\n";
  if (!p.sensors.empty()) {
    os << "    sensors: [";
    for (std::size_t k = 0; k < p.sensors.size(); ++k) {
      os << (k ? ", " : "") << quoted(p.sensors[k]);
    }
    os << "]\n";
  }
  if (!p.params.empty()) os << "    params: " << params(p.params) << "\n";
}

// One dataset's keys at `indent`; the merged stream's keys (mode, window,
// lazy, budget) only with stream_keys (the first dataset).
void formatDataset(std::ostream& os, const DatasetConfig& d, const char* first, const char* indent,
                   bool stream_keys) {
  os << first << "type: " << quoted(d.type) << "\n";
  if (!d.path.empty()) os << indent << "path: " << quoted(d.path.string()) << "\n";
  if (stream_keys) {
    if (d.mode == core::ReadMode::kTimeWindow) {
      os << indent << "mode: window\n";
      if (d.start_s) os << indent << "start: " << real(*d.start_s) << "\n";
      if (d.end_s) os << indent << "end: " << real(*d.end_s) << "\n";
    } else {
      os << indent << "mode: stream\n";
    }
  }
  os << indent << "error_policy: " << orderPolicyName(d.error_policy) << "\n";
  if (stream_keys) {
    os << indent << "lazy: " << boolean(d.lazy) << "\n";
    os << indent << "memory_budget_mb: " << real(d.memory_budget_mb) << "\n";
  }
  if (!d.params.empty()) os << indent << "params: " << params(d.params) << "\n";
}

// `dataset:` for one, `datasets:` (a list) for several.
void formatDatasets(std::ostream& os, const Config& c) {
  if (c.extra_datasets.empty()) {
    os << "dataset:\n";
    formatDataset(os, c.dataset, "  ", "  ", true);
    return;
  }
  os << "datasets:\n";
  formatDataset(os, c.dataset, "  - ", "    ", true);
  for (const DatasetConfig& d : c.extra_datasets) formatDataset(os, d, "  - ", "    ", false);
}

void formatSensors(std::ostream& os, const Config& c) {
  if (c.sensors.empty()) return;
  os << "sensors:\n";
  for (const SensorConfig& s : c.sensors) {
    os << "  - id: " << quoted(s.id) << "\n    frame: " << quoted(s.frame) << "\n";
    if (const auto* p2 = std::get_if<core::Pose2>(&s.extrinsic)) {
      os << "    extrinsic: " << list({p2->x(), p2->y(), p2->theta()}) << "\n";
    } else if (const auto* p3 = std::get_if<core::Pose3>(&s.extrinsic)) {
      os << "    extrinsic: " << list(poseList(*p3)) << "\n";
    }
  }
}

void formatBackend(std::ostream& os, const core::BackendOptions& b) {
  os << "backend:\n"
     << "  mode: " << core::toString(b.mode) << "\n"
     << "  solver: " << core::toString(b.solver) << "\n"
     << "  linear_solver: " << core::enumName(detail::kLinearSolverNames, b.linear_solver) << "\n"
     << "  max_iterations: " << b.max_iterations << "\n"
     << "  max_iterations_per_update: " << b.max_iterations_per_update << "\n"
     << "  initial_trust_region_radius: " << real(b.initial_trust_region_radius) << "\n"
     << "  function_tolerance: " << real(b.function_tolerance) << "\n"
     << "  parameter_tolerance: " << real(b.parameter_tolerance) << "\n"
     << "  gradient_tolerance: " << real(b.gradient_tolerance) << "\n"
     << "  num_threads: " << b.num_threads << "\n"
     << "  window_size: " << b.window_size << "\n"
     << "  relinearize_threshold: " << real(b.relinearize_threshold) << "\n"
     << "  activate_loop_span: " << boolean(b.activate_loop_span) << "\n"
     << "  loop_span_chi2_per_dim: " << real(b.loop_span_chi2_per_dim) << "\n"
     << "  batch_every: " << b.batch_every << "\n"
     << "  auto_batch_tolerance: " << real(b.auto_batch_tolerance) << "\n"
     << "  lag: " << b.lag << "\n"
     << "  retain_marginalized_estimates: " << boolean(b.retain_marginalized_estimates) << "\n";
}

void formatMapper(std::ostream& os, const core::MapperOptions& m) {
  os << "mapper:\n"
     << "  dimension: " << m.dimension << "\n"
     << "  commit_delay: " << real(m.commit_delay_s) << "\n"
     << "  time_tolerance: " << real(static_cast<double>(m.time_tolerance_ns) * 1e-9) << "\n"
     << "  max_source_wait: " << real(m.max_source_wait_s) << "\n"
     << "  null_motion: {sigma_translation: " << real(m.null_motion_sigma_translation)
     << ", sigma_rotation: " << real(m.null_motion_sigma_rotation) << "}\n"
     << "  anchor: {mode: " << core::toString(m.anchor)
     << ", sigma_translation: " << real(m.anchor_sigma_translation)
     << ", sigma_rotation: " << real(m.anchor_sigma_rotation) << "}\n";
  if (m.dimension == 2) {
    os << "  initial_pose: "
       << list({m.initial_pose2.x(), m.initial_pose2.y(), m.initial_pose2.theta()}) << "\n";
  } else {
    os << "  initial_pose: " << list(poseList(m.initial_pose3)) << "\n";
  }
  os << "  optimize_on_commit: " << boolean(m.optimize_on_commit) << "\n"
     << "  batch_on_finish: " << boolean(m.batch_on_finish) << "\n"
     << "  history: " << core::toString(m.history) << "\n";
}

void formatOutput(std::ostream& os, const OutputConfig& output) {
  os << "output:\n  dir: " << quoted(output.dir.string()) << "\n"
     << "  report: " << boolean(output.report) << "\n";
  if (!output.plugins.empty()) {
    os << "  plugins:\n";
    for (const PluginConfig& p : output.plugins) {
      std::ostringstream entry;
      plugin(entry, p);
      // Indent the list entry under output.plugins.
      std::istringstream lines(entry.str());
      for (std::string line; std::getline(lines, line);) os << "  " << line << "\n";
    }
  }
}

}  // namespace

std::string formatConfig(const Config& c) {
  std::ostringstream os;
  formatDatasets(os, c);
  formatSensors(os, c);
  if (!c.plugins.empty()) {
    os << "plugins:\n";
    for (const PluginConfig& p : c.plugins) plugin(os, p);
  }
  if (!c.plugin_modules.empty()) {
    os << "plugin_modules:\n";
    for (const PluginModuleConfig& m : c.plugin_modules) {
      os << "  - " << quoted(m.path.string()) << "\n";
    }
  }
  formatBackend(os, c.backend);
  formatMapper(os, c.mapper);
  os << "clock:\n"
     << "  rate: " << real(c.clock.rate) << "\n"
     << "  as_fast_as_possible: " << boolean(c.clock.as_fast_as_possible) << "\n"
     << "  start_offset: " << real(c.clock.start_offset_s) << "\n"
     << "  max_sleep: " << real(c.clock.max_sleep_s) << "\n";
  formatOutput(os, c.output);
  os << "run:\n"
     << "  commit_period: " << real(c.run.commit_period_s) << "\n"
     << "  element_errors: " << elementErrorPolicyName(c.run.element_errors) << "\n";
  os << "logging:\n  level: " << c.logging.level << "\n";
  return os.str();
}

}  // namespace omnimapper::io
