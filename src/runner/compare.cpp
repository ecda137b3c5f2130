// runCompare: the runs, their evaluation, the overlay plots and the tables.
#include "omnimapper/runner/compare.h"

#include <cmath>
#include <cstdio>
#include <iterator>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

#include "omnimapper/eval/svg_plot.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/config.h"
#include "omnimapper/report/html_page.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/runner/run_overrides.h"
#include "run_setup.h"

namespace omnimapper::runner {

namespace fs = std::filesystem;
using core::Result;
using core::Status;
using detail::runnerLogger;

namespace {

// ---- names ----------------------------------------------------------------

std::string sanitize(const std::string& name, const std::string& fallback) {
  std::string out;
  for (char c : name) {
    const bool safe = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '.' || c == '_' || c == '-';
    out += safe ? c : '_';
  }
  // "." and ".." would not be folders of their own.
  if (out.empty() || out == "." || out == "..") return fallback;
  return out;
}

// "data/seq1/" names the folder seq1: a trailing separator leaves an empty filename.
std::string datasetName(const fs::path& path) {
  fs::path p = path.lexically_normal();
  if (p.filename().empty()) p = p.parent_path();
  return sanitize(p.stem().string(), "dataset");
}

// Unique names in order: the second "a" becomes "a-2".
std::vector<std::string> uniqueNames(const std::vector<std::string>& names) {
  std::vector<std::string> out;
  std::set<std::string> taken;
  for (const std::string& n : names) {
    std::string candidate = n;
    for (int k = 2; taken.count(candidate); ++k) candidate = n + "-" + std::to_string(k);
    taken.insert(candidate);
    out.push_back(candidate);
  }
  return out;
}

// ---- one run --------------------------------------------------------------

// Ground-truth files are read once, whichever run asks first.
class GroundTruthCache {
 public:
  explicit GroundTruthCache(io::OrderPolicy order) : order_(order) {}

  const Result<core::Trajectory>& get(const fs::path& path) {
    auto it = cache_.find(path);
    if (it != cache_.end()) return it->second;
    io::TrajectoryReadOptions o;
    o.order_policy = order_;
    io::TrajectoryReadStats stats;
    Result<core::Trajectory> r = io::readTrajectory(path, o, &stats);
    if (r.ok() && stats.dropped_unsorted + stats.dropped_duplicates + stats.reordered > 0) {
      runnerLogger().info(
          "ground truth {}: {} reordered, {} unsorted and {} duplicate stamps "
          "dropped (order policy {})",
          path.string(), stats.reordered, stats.dropped_unsorted, stats.dropped_duplicates,
          io::orderPolicyName(order_));
    }
    return cache_.emplace(path, std::move(r)).first->second;
  }

 private:
  io::OrderPolicy order_;
  std::map<fs::path, Result<core::Trajectory>> cache_;
};

// What a row needs besides its table cells: the trajectory for the overlay.
struct RunOutput {
  core::Trajectory estimate;
  std::optional<eval::Similarity3> alignment;  ///< set when evaluated
  const core::Trajectory* ground_truth = nullptr;
};

void addNote(CompareRow& row, const std::string& note) {
  row.note += (row.note.empty() ? "" : "; ") + note;
}

void fail(CompareRow& row, const std::string& error) {
  if (row.ok) {
    row.ok = false;
    row.status = error;
  } else {
    row.status += "; " + error;
  }
}

Result<io::Config> runConfig(const CompareOptions& options, const CompareRow& row) {
  RunOverrides o;
  o.dataset = row.dataset_path;
  o.output_dir = row.output_dir;
  o.fast = true;
  o.log_level = options.log_level;
  return loadRunConfig(row.config_path, o, "compare");
}

void evaluateRow(const CompareOptions& options, const fs::path& gt_override,
                 GroundTruthCache& truths, CompareRow& row, RunOutput& out,
                 const std::optional<fs::path>& reader_gt) {
  const fs::path gt_path = !gt_override.empty() ? gt_override : reader_gt.value_or(fs::path());
  if (gt_path.empty()) {
    addNote(row, "no ground truth (the reader has none; pass --ground-truth)");
    return;
  }
  row.ground_truth = gt_path;
  const Result<core::Trajectory>& gt = truths.get(gt_path);
  if (!gt.ok()) {
    fail(row, "ground truth: " + gt.error());
    return;
  }
  out.ground_truth = &*gt;
  if (out.estimate.empty()) {
    fail(row, "evaluation: the run produced no poses");
    return;
  }
  auto r = eval::evaluate(*gt, out.estimate, options.evaluation);
  if (!r.ok()) {
    fail(row, "evaluation: " + r.error());
    return;
  }
  out.alignment = r->alignment;
  row.ate_rmse_m = r->ape.translation.rmse;
  row.ate_max_m = r->ape.translation.max;
  row.rpe_trans_rmse_m = r->rpe.translation.rmse;
  row.rpe_rot_rmse_deg = r->rpe.rotation_deg.rmse;
  if (r->drift.segments.empty()) {
    row.drift_too_short = true;
  } else {
    row.drift_percent = r->drift.translation_percent;
    row.drift_deg_per_100m = r->drift.rotation_deg_per_100m;
  }
}

RunOutput runOne(const CompareOptions& options, const core::PluginRegistry& registry,
                 const fs::path& gt_override, GroundTruthCache& truths, CompareRow& row) {
  RunOutput out;
  row.ok = true;
  auto config = runConfig(options, row);
  if (!config.ok()) {
    fail(row, config.error());
    return out;
  }
  const bool reset = resetPeakResident();
  auto summary = runMapping(*config, registry);
  if (!summary.ok()) {
    fail(row, summary.error());
    return out;
  }
  if (!summary->status) fail(row, "run: " + summary->status.message());
  row.runtime_s = summary->wall_time_s;
  const double span = core::secondsBetween(summary->dataset_time.start, summary->dataset_time.end);
  if (span > 0.0 && summary->wall_time_s > 0.0) row.realtime_factor = span / summary->wall_time_s;
  if (summary->peak_memory_kb) {
    row.peak_memory_mib = static_cast<double>(*summary->peak_memory_kb) / 1024.0;
    if (!reset) addNote(row, "peak memory is the process's so far (VmHWM could not be reset)");
  }
  row.loop_closures = summary->loop_closures;
  out.estimate = std::move(summary->trajectory);
  row.poses = out.estimate.size();
  evaluateRow(options, gt_override, truths, row, out, summary->ground_truth_path);
  return out;
}

// ---- overlay --------------------------------------------------------------

std::vector<Eigen::Vector2d> xy(const core::Trajectory& t,
                                const std::optional<eval::Similarity3>& alignment) {
  std::vector<Eigen::Vector2d> points;
  points.reserve(t.size());
  for (const core::StampedPose3& p : t) {
    const Eigen::Vector3d v =
        alignment ? alignment->apply(p.pose.translation()) : Eigen::Vector3d(p.pose.translation());
    points.emplace_back(v.x(), v.y());
  }
  return points;
}

// `inline_id` empty: a standalone .svg file; else the bare <svg> element for
// compare.html, its ids prefixed with inline_id.
std::string overlaySvg(const std::string& dataset, const std::vector<CompareRow>& rows,
                       const std::vector<RunOutput>& outputs, const CompareOptions& options,
                       const std::string& inline_id = "") {
  // Matplotlib's tab10 after its first colour; the ground truth is black.
  static const char* const kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                         "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  std::vector<eval::PlotSeries> series;
  const core::Trajectory* gt = nullptr;
  for (const RunOutput& o : outputs) {
    if (o.ground_truth != nullptr) {
      gt = o.ground_truth;
      break;
    }
  }
  if (gt != nullptr) series.push_back({"ground truth", "#000000", xy(*gt, std::nullopt)});
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (outputs[k].estimate.empty()) continue;
    std::string label = rows[k].config;
    if (!outputs[k].alignment) label += " (unaligned)";
    series.push_back({label, kColours[k % 10], xy(outputs[k].estimate, outputs[k].alignment)});
  }
  eval::PlotOptions plot;
  plot.title = dataset + ": " + (gt ? "ground truth and estimates" : "estimates") + ", alignment " +
               eval::alignmentModeName(options.evaluation.alignment);
  plot.x_label = "x (m)";
  plot.y_label = "y (m)";
  plot.equal_aspect = true;
  if (!inline_id.empty()) {
    plot.id = inline_id;
    plot.xml_declaration = false;
  }
  return eval::svgLinePlot(series, plot);
}

// ---- tables ---------------------------------------------------------------

std::string number(double v, const char* format) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

// The shared cell logic of both tables: "n/a" when not computed, blank for a
// too-short drift.
struct Cells {
  const char* format;
  std::string operator()(const std::optional<double>& v) const {
    return v ? number(*v, format) : "n/a";
  }
  std::string drift(const CompareRow& r, const std::optional<double>& v) const {
    if (r.drift_too_short) return "";
    return (*this)(v);
  }
};

std::vector<std::string> cells(const CompareRow& r, bool markdown) {
  // Markdown rounds for reading; the CSV keeps every digit that matters.
  const auto f = [markdown](const char* md) { return Cells{markdown ? md : "%.9g"}; };
  return {r.dataset,
          r.config,
          std::to_string(r.poses),
          f("%.3f")(r.ate_rmse_m),
          f("%.3f")(r.ate_max_m),
          f("%.4f")(r.rpe_trans_rmse_m),
          f("%.3f")(r.rpe_rot_rmse_deg),
          f("%.2f").drift(r, r.drift_percent),
          f("%.2f").drift(r, r.drift_deg_per_100m),
          f("%.2f")(r.runtime_s),
          f("%.1f")(r.realtime_factor),
          f("%.1f")(r.peak_memory_mib),
          r.loop_closures ? std::to_string(*r.loop_closures) : "n/a",
          r.status,
          r.note};
}

std::string markdownCell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string csvCell(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// compare.html: the table (rounded as in compare.md, every cell's full
// precision in its data-value) and one overlay per dataset, inline.
std::string compareHtml(const std::vector<CompareRow>& rows, const CompareOptions& options,
                        const std::vector<std::pair<std::string, std::string>>& overlays) {
  static const char* const kKeys[] = {"",
                                      "",
                                      "poses",
                                      "ate_rmse_m",
                                      "ate_max_m",
                                      "rpe_trans_rmse_m",
                                      "rpe_rot_rmse_deg",
                                      "drift_percent",
                                      "drift_deg_per_100m",
                                      "runtime_s",
                                      "realtime_factor",
                                      "peak_memory_mib",
                                      "loop_closures"};
  report::HtmlPage page("OmniMapper comparison");
  page.heading("Runs", "runs");
  page.paragraph(std::string("Alignment ") + eval::alignmentModeName(options.evaluation.alignment) +
                 ", RPE delta " + number(options.evaluation.rpe.delta, "%g") + " " +
                 eval::deltaUnitName(options.evaluation.rpe.unit) +
                 ". ATE and RPE are RMSEs in metres (rotation in degrees); each run's own "
                 "report is <dataset>/<config>/report.html.");
  std::vector<std::vector<report::HtmlCell>> table;
  for (const CompareRow& r : rows) {
    const std::vector<std::string> shown = cells(r, true), exact = cells(r, false);
    std::vector<report::HtmlCell> row;
    for (std::size_t k = 0; k < shown.size(); ++k) {
      const bool numeric =
          k < std::size(kKeys) && kKeys[k][0] != '\0' && exact[k] != "n/a" && !exact[k].empty();
      row.push_back({shown[k],
                     numeric ? r.dataset + "/" + r.config + "." + kKeys[k] : std::string(),
                     numeric ? exact[k] : std::string()});
    }
    table.push_back(std::move(row));
  }
  page.table({"dataset", "config", "poses", "ATE RMSE (m)", "ATE max (m)", "RPE trans RMSE (m)",
              "RPE rot RMSE (deg)", "drift (%)", "drift (deg/100 m)", "runtime (s)",
              "real-time factor", "peak memory (MiB)", "loop closures", "status", "note"},
             table);
  page.heading("Trajectories", "trajectories");
  for (const auto& [dataset, svg] : overlays) {
    page.plot("overlay_" + dataset, svg,
              dataset + ": every config's estimate, each moved by its own alignment.");
  }
  return page.html();
}

Status makeFolder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Status::Error("cannot create folder '" + dir.string() + "': " + ec.message());
  return Status::Ok();
}

}  // namespace

Status CompareOptions::validate() const {
  if (configs.empty()) return Status::Error("compare: no configuration given");
  if (datasets.empty()) return Status::Error("compare: no dataset given (--dataset)");
  if (!ground_truths.empty() && ground_truths.size() != datasets.size()) {
    return Status::Error("compare: " + std::to_string(ground_truths.size()) +
                         " ground-truth files for " + std::to_string(datasets.size()) +
                         " datasets (give one per dataset, in order, or none)");
  }
  if (output_dir.empty()) return Status::Error("compare: no output folder given");
  if (std::string e = evaluation.validate(); !e.empty()) return Status::Error("compare: " + e);
  return Status::Ok();
}

std::size_t CompareResult::succeeded() const {
  std::size_t n = 0;
  for (const CompareRow& r : rows) n += r.ok ? 1 : 0;
  return n;
}

Result<CompareResult> runCompare(const CompareOptions& options,
                                 const core::PluginRegistry& registry) {
  if (Status s = options.validate(); !s) return s;
  std::vector<std::string> dataset_names, config_names;
  for (const fs::path& d : options.datasets) dataset_names.push_back(datasetName(d));
  for (const fs::path& c : options.configs) {
    config_names.push_back(sanitize(c.stem().string(), "config"));
  }
  dataset_names = uniqueNames(dataset_names);
  config_names = uniqueNames(config_names);
  if (Status s = makeFolder(options.output_dir); !s) return s;

  CompareResult result;
  std::vector<std::pair<std::string, std::string>> overlays;  ///< dataset, inline SVG
  GroundTruthCache truths(options.ground_truth_order);
  for (std::size_t d = 0; d < options.datasets.size(); ++d) {
    const fs::path dataset_dir = options.output_dir / dataset_names[d];
    if (Status s = makeFolder(dataset_dir); !s) return s;
    const fs::path gt_override =
        options.ground_truths.empty() ? fs::path() : options.ground_truths[d];
    std::vector<CompareRow> rows;
    std::vector<RunOutput> outputs;
    for (std::size_t c = 0; c < options.configs.size(); ++c) {
      CompareRow row;
      row.dataset = dataset_names[d];
      row.config = config_names[c];
      row.dataset_path = options.datasets[d];
      row.config_path = options.configs[c];
      row.output_dir = dataset_dir / config_names[c];
      outputs.push_back(runOne(options, registry, gt_override, truths, row));
      if (options.on_row) options.on_row(row);
      rows.push_back(std::move(row));
    }
    const fs::path overlay = dataset_dir / "overlay.svg";
    if (Status s =
            io::writeFileAtomic(overlay, overlaySvg(dataset_names[d], rows, outputs, options));
        !s) {
      return s;
    }
    result.overlays.push_back(overlay);
    overlays.emplace_back(dataset_names[d], overlaySvg(dataset_names[d], rows, outputs, options,
                                                       "overlay-" + std::to_string(d)));
    for (CompareRow& r : rows) result.rows.push_back(std::move(r));
  }

  result.markdown = options.output_dir / "compare.md";
  result.csv = options.output_dir / "compare.csv";
  if (Status s = io::writeFileAtomic(result.markdown, compareMarkdown(result.rows, options)); !s) {
    return s;
  }
  if (Status s = io::writeFileAtomic(result.csv, compareCsv(result.rows)); !s) return s;
  result.html = options.output_dir / "compare.html";
  if (Status s = io::writeFileAtomic(result.html, compareHtml(result.rows, options, overlays));
      !s) {
    return s;
  }
  return result;
}

std::string compareMarkdown(const std::vector<CompareRow>& rows, const CompareOptions& options) {
  std::ostringstream md;
  const eval::RpeOptions& rpe = options.evaluation.rpe;
  md << "# OmniMapper comparison\n\n";
  md << "Alignment " << eval::alignmentModeName(options.evaluation.alignment) << ", RPE delta "
     << number(rpe.delta, "%g") << ' ' << eval::deltaUnitName(rpe.unit)
     << ", ground-truth order policy " << io::orderPolicyName(options.ground_truth_order)
     << ". ATE and RPE are RMSEs in metres (rotation in degrees); drift is the KITTI "
        "translation (%) and rotation (deg/100 m) drift, blank when the trajectory is shorter "
        "than 100 m; the real-time factor is the dataset time span over the runtime.\n\n";
  md << "| dataset | config | poses | ATE RMSE (m) | ATE max (m) | RPE trans RMSE (m) | "
        "RPE rot RMSE (deg) | drift (%) | drift (deg/100 m) | runtime (s) | real-time factor | "
        "peak memory (MiB) | loop closures | status |\n";
  md << "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|---|\n";
  bool any_note = false;
  for (const CompareRow& r : rows) {
    std::vector<std::string> c = cells(r, true);
    c.pop_back();  // the notes follow the table
    md << '|';
    for (const std::string& cell : c) md << ' ' << markdownCell(cell) << " |";
    md << '\n';
    any_note = any_note || !r.note.empty();
  }
  if (any_note) {
    md << "\nNotes:\n\n";
    for (const CompareRow& r : rows) {
      if (!r.note.empty()) md << "- " << r.dataset << " / " << r.config << ": " << r.note << '\n';
    }
  }
  md << "\nOverlays:";
  std::set<std::string> seen;
  for (const CompareRow& r : rows) {
    if (!seen.insert(r.dataset).second) continue;
    md << (seen.size() > 1 ? ", " : " ") << '[' << r.dataset << "](" << r.dataset
       << "/overlay.svg)";
  }
  md << '\n';
  return md.str();
}

std::string compareCsv(const std::vector<CompareRow>& rows) {
  std::ostringstream csv;
  csv << "dataset,config,poses,ate_rmse_m,ate_max_m,rpe_trans_rmse_m,rpe_rot_rmse_deg,"
         "drift_percent,drift_deg_per_100m,runtime_s,realtime_factor,peak_memory_mib,"
         "loop_closures,status,note\n";
  for (const CompareRow& r : rows) {
    const std::vector<std::string> c = cells(r, false);
    for (std::size_t k = 0; k < c.size(); ++k) csv << (k ? "," : "") << csvCell(c[k]);
    csv << '\n';
  }
  return csv.str();
}

}  // namespace omnimapper::runner
