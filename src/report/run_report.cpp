// The run report: reads OUT/summary.json and the optional files beside it,
// evaluates the trajectory against OUT/ground_truth.tum with the library's
// eval (the same call and options as `omnimapper eval`), and lays out the page.
#include "omnimapper/report/run_report.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/eval/json_report.h"
#include "omnimapper/eval/svg_plot.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/line_source.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/report/html_page.h"
#include "map_cloud.h"
#include "top_view.h"

namespace omnimapper::report {

namespace fs = std::filesystem;
using core::Result;
using core::Status;
using Json = nlohmann::json;

namespace {

constexpr const char* kEstimateColour = "#1f77b4";
constexpr const char* kTruthColour = "#555555";
constexpr const char* kLoopColour = "#d62728";

Result<Json> readSummary(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    return Status::Error("'" + path.string() +
                         "' not found: not the output folder of a run (omnimapper run writes it)");
  }
  auto text = io::readWholeFile(path);
  if (!text.ok()) return text.status();
  Json doc = Json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded() || !doc.is_object()) {
    return Status::Error(path.string() + ": not a JSON object");
  }
  if (doc.value("format", "") != "omnimapper run summary" || doc.value("version", 0) != 1) {
    return Status::Error(path.string() +
                         ": expected \"format\": \"omnimapper run summary\", \"version\": 1");
  }
  return doc;
}

// A key of the summary with the expected JSON type, or an error naming both.
Result<const Json*> member(const Json& doc, const char* key, Json::value_t type,
                           const fs::path& file) {
  auto it = doc.find(key);
  const bool number_ok = type == Json::value_t::number_float && it != doc.end() && it->is_number();
  if (it == doc.end() || (it->type() != type && !number_ok)) {
    return Status::Error(file.string() + ": key '" + key + "' missing or of the wrong type");
  }
  return &*it;
}

Result<core::Trajectory> trajectoryOf(const Json& doc, const fs::path& file) {
  auto t = member(doc, "trajectory", Json::value_t::object, file);
  if (!t.ok()) return t.status();
  const Json& stamps = (**t).value("stamps_ns", Json::array());
  const Json& poses = (**t).value("poses", Json::array());
  if (!stamps.is_array() || !poses.is_array() || stamps.size() != poses.size()) {
    return Status::Error(file.string() +
                         ": trajectory: expected equally long stamps_ns and poses arrays");
  }
  core::Trajectory out;
  out.reserve(stamps.size());
  for (std::size_t k = 0; k < stamps.size(); ++k) {
    const Json& p = poses[k];
    bool ok = stamps[k].is_number_integer() && p.is_array() && p.size() == 7;
    for (std::size_t j = 0; ok && j < 7; ++j) ok = p[j].is_number();
    if (!ok) {
      return Status::Error(file.string() + ": trajectory.poses[" + std::to_string(k) +
                           "]: expected an integer stamp and [x, y, z, qx, qy, qz, qw]");
    }
    const Eigen::Quaterniond q(p[6].get<double>(), p[3].get<double>(), p[4].get<double>(),
                               p[5].get<double>());
    const Eigen::Vector3d xyz(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (Status s = out.append(core::Timestamp(stamps[k].get<std::int64_t>()), core::Pose3(q, xyz));
        !s) {
      return Status::Error(file.string() + ": trajectory: " + s.message());
    }
  }
  return out;
}

// At most `max` points: every k-th and always the last, so the shape and the
// end point survive.
std::vector<Eigen::Vector2d> decimate(const std::vector<Eigen::Vector2d>& points, std::size_t max) {
  if (points.size() <= max || max < 2) return points;
  const std::size_t step = (points.size() + max - 2) / (max - 1);
  std::vector<Eigen::Vector2d> out;
  for (std::size_t k = 0; k < points.size(); k += step) out.push_back(points[k]);
  if ((points.size() - 1) % step != 0) out.push_back(points.back());
  return out;
}

std::vector<Eigen::Vector2d> xyOf(const core::Trajectory& t) {
  std::vector<Eigen::Vector2d> xy;
  xy.reserve(t.size());
  for (const core::StampedPose3& p : t) xy.push_back(p.pose.translation().head<2>());
  return xy;
}

eval::PlotOptions plotOptions(const std::string& id, const std::string& title,
                              const std::string& x_label, const std::string& y_label) {
  eval::PlotOptions o;
  o.id = id;
  o.title = title;
  o.x_label = x_label;
  o.y_label = y_label;
  o.width = 640;
  o.height = 400;
  o.xml_declaration = false;
  return o;
}

// A histogram as bars: about sqrt(n) bins (5..40) over [0, max].
eval::PlotSeries histogram(const std::vector<double>& values, const std::string& label,
                           const char* colour) {
  eval::PlotSeries s{label, colour, {}, eval::PlotStyle::kBars, 0.0};
  if (values.empty()) return s;
  const double hi = *std::max_element(values.begin(), values.end());
  const int bins =
      std::clamp(static_cast<int>(std::sqrt(static_cast<double>(values.size()))), 5, 40);
  const double width = hi > 0.0 ? hi / bins : 1.0;
  std::vector<double> counts(static_cast<std::size_t>(bins), 0.0);
  for (const double v : values) {
    const int b = std::clamp(static_cast<int>(v / width), 0, bins - 1);
    counts[static_cast<std::size_t>(b)] += 1.0;
  }
  for (int b = 0; b < bins; ++b) {
    s.points.emplace_back((b + 0.5) * width, counts[static_cast<std::size_t>(b)]);
  }
  s.bar_width = 0.9 * width;
  return s;
}

// Every numeric leaf of `doc` with its key path, in document order.
void flatten(const Json& doc, const std::string& path,
             std::vector<std::pair<std::string, const Json*>>& out) {
  if (doc.is_number()) {
    out.emplace_back(path, &doc);
  } else if (doc.is_object()) {
    for (auto it = doc.begin(); it != doc.end(); ++it) {
      flatten(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
    }
  } else if (doc.is_array()) {
    for (std::size_t k = 0; k < doc.size(); ++k) {
      flatten(doc[k], path + "[" + std::to_string(k) + "]", out);
    }
  }
}

HtmlCell numberCell(const std::string& key, const Json& v) {
  HtmlCell c;
  c.key = key;
  c.value = v.dump();
  c.text = v.is_number_float() ? roundedNumber(v.get<double>()) : v.dump();
  return c;
}

std::string fixed(double v, int decimals) {
  char buf[48];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::vector<fs::path> filesWithExtension(const fs::path& dir, const std::vector<std::string>& ext) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string e = entry.path().extension().string();
    if (std::find(ext.begin(), ext.end(), e) != ext.end()) out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

// "map_" + the file name with '.' as '_' (map.png -> map_map_png).
std::string plotName(const fs::path& file) {
  std::string name = "map_" + file.filename().string();
  std::replace(name.begin(), name.end(), '.', '_');
  return name;
}

class ReportBuilder {
 public:
  ReportBuilder(const fs::path& dir, const Json& summary, const RunReportOptions& options)
      : dir_(dir),
        summary_(summary),
        options_(options),
        page_("OmniMapper run report: " + dir.filename().string()) {}

  Status build() {
    auto trajectory = trajectoryOf(summary_, dir_ / "summary.json");
    if (!trajectory.ok()) return trajectory.status();
    estimate_ = std::move(trajectory).value();
    const fs::path gt_path = dir_ / "ground_truth.tum";
    std::error_code ec;
    if (fs::exists(gt_path, ec)) {
      auto gt = io::readTrajectory(gt_path);
      if (!gt.ok()) return gt.status();
      truth_ = std::move(gt).value();
    }
    summarySection();
    trajectorySection();
    if (Status s = accuracySection(); !s) return s;
    pluginSection();
    optimisationSection();
    if (Status s = mapSection(); !s) return s;
    configSection();
    return Status::Ok();
  }

  std::string html() const { return page_.html(); }

 private:
  void summarySection() {
    page_.heading("Run summary", "summary");
    const std::string status = summary_.value("status", "unknown");
    if (status != "ok") page_.paragraph("The run reported an error: " + status);
    std::vector<std::vector<HtmlCell>> rows;
    for (const char* key :
         {"elements_read", "elements_dispatched", "element_errors", "poses", "factors",
          "loop_closures", "final_chi2", "optimisation_time_s", "wall_time_s", "peak_memory_kb"}) {
      auto it = summary_.find(key);
      if (it == summary_.end() || !it->is_number()) continue;
      rows.push_back({HtmlCell{key, "", ""}, numberCell(std::string("summary.") + key, *it)});
    }
    page_.table({"quantity", "value"}, rows);
    page_.preformatted("summary-text", summary_.value("summary_text", ""));
  }

  void trajectorySection() {
    page_.heading("Trajectory", "trajectory");
    std::vector<eval::PlotSeries> series;
    if (truth_) {
      series.push_back(
          {"ground truth", kTruthColour, decimate(xyOf(*truth_), options_.max_plot_points)});
    }
    series.push_back(
        {"estimate", kEstimateColour, decimate(xyOf(estimate_), options_.max_plot_points)});
    eval::PlotSeries loops{"loop closures", kLoopColour, {}, eval::PlotStyle::kSegments, 0.0};
    std::size_t drawn = 0, listed = 0;
    for (const Json& e : summary_.value("loop_closure_edges", Json::array())) {
      ++listed;
      if (!e.is_array() || e.size() != 2 || !e[0].is_number_integer() ||
          !e[1].is_number_integer()) {
        continue;
      }
      const auto a = estimate_.find(core::Timestamp(e[0].get<std::int64_t>()));
      const auto b = estimate_.find(core::Timestamp(e[1].get<std::int64_t>()));
      if (!a || !b) continue;
      loops.points.push_back(estimate_.pose(*a).translation().head<2>());
      loops.points.push_back(estimate_.pose(*b).translation().head<2>());
      ++drawn;
    }
    if (drawn > 0) series.push_back(std::move(loops));
    eval::PlotOptions o = plotOptions("trajectory", "Trajectory, top view (xy)", "x (m)", "y (m)");
    o.equal_aspect = true;
    o.width = 800;
    o.height = 600;
    page_.plot("trajectory", eval::svgLinePlot(series, o),
               std::to_string(estimate_.size()) + " estimated poses" +
                   (truth_ ? ", ground truth from ground_truth.tum (in the estimate's frame)"
                           : ", no ground_truth.tum") +
                   "; " + std::to_string(drawn) + " of " + std::to_string(listed) +
                   " loop closures drawn.");
  }

  Status accuracySection() {
    page_.heading("Accuracy", "accuracy");
    if (!truth_) {
      page_.paragraph(
          "No ground_truth.tum in the output folder: the dataset reader has no "
          "reference, so there is nothing to evaluate.");
      return Status::Ok();
    }
    // The call `omnimapper eval --json ground_truth.tum trajectory.tum` makes, with its defaults,
    // on the same doubles: trajectory.tum when the run wrote one, else the summary's estimate.
    // The two hold the same numbers, but the TUM reader normalises a quaternion twice (its norm
    // check, then Pose3) and the summary's once, which can differ by an ulp, and a rotation
    // error near zero comes from acos, which turns that ulp into a visible digit.
    const eval::EvaluationOptions options;
    core::Trajectory from_file;
    std::error_code ec;
    if (fs::exists(dir_ / "trajectory.tum", ec)) {
      auto t = io::readTrajectory(dir_ / "trajectory.tum");
      if (!t.ok()) return t.status();
      from_file = std::move(t).value();
    }
    auto result = eval::evaluate(*truth_, from_file.empty() ? estimate_ : from_file, options);
    if (!result.ok()) {
      page_.paragraph("The evaluation against ground_truth.tum failed: " + result.error());
      return Status::Ok();
    }
    auto json = eval::toJson(*result, options);
    if (!json.ok()) return json.status();
    const Json doc = Json::parse(*json);
    page_.paragraph(
        "The trajectory against ground_truth.tum, as `omnimapper eval --json "
        "OUT/ground_truth.tum OUT/trajectory.tum` computes it: SE(3) alignment, RPE "
        "over consecutive poses, association within 0.01 s.");
    std::vector<std::vector<HtmlCell>> rows;
    for (const char* stat : {"rmse", "mean", "median", "std", "min", "max", "sse"}) {
      std::vector<HtmlCell> row{HtmlCell{stat, "", ""}};
      for (const char* metric : {"ape", "rpe"}) {
        const Json& m = doc.at(metric);
        row.push_back(numberCell("accuracy." + std::string(metric) + "." + stat, m.at(stat)));
        row.push_back(numberCell("accuracy." + std::string(metric) + ".rot_deg." + stat,
                                 m.at("rot_deg").at(stat)));
      }
      rows.push_back(std::move(row));
    }
    page_.table({"statistic", "APE (m)", "APE (deg)", "RPE (m)", "RPE (deg)"}, rows);

    const eval::ApeResult& ape = result->ape;
    std::vector<Eigen::Vector2d> over_time, over_distance, rot_over_time;
    double travelled = 0.0;
    for (std::size_t k = 0; k < ape.stamps.size(); ++k) {
      const double t = core::secondsBetween(ape.stamps.front(), ape.stamps[k]);
      if (k > 0) {
        travelled +=
            (result->matched.gt[k].translation() - result->matched.gt[k - 1].translation()).norm();
      }
      over_time.emplace_back(t, ape.translation_errors[k]);
      over_distance.emplace_back(travelled, ape.translation_errors[k]);
      rot_over_time.emplace_back(t, ape.rotation_errors_deg[k]);
    }
    const std::size_t max = options_.max_plot_points;
    page_.plot("ape_time",
               eval::svgLinePlot(
                   {{"APE translation", kLoopColour, decimate(over_time, max)}},
                   plotOptions("ape-time", "APE over time", "time since start (s)", "APE (m)")));
    page_.plot("ape_distance",
               eval::svgLinePlot({{"APE translation", kLoopColour, decimate(over_distance, max)}},
                                 plotOptions("ape-distance", "APE over distance travelled",
                                             "distance along the ground truth (m)", "APE (m)")));
    page_.plot("ape_rotation_time",
               eval::svgLinePlot({{"APE rotation", "#9467bd", decimate(rot_over_time, max)}},
                                 plotOptions("ape-rot-time", "APE rotation over time",
                                             "time since start (s)", "APE (deg)")));
    page_.plot("rpe_translation_histogram",
               eval::svgLinePlot(
                   {histogram(result->rpe.translation_errors, "pose pairs", kEstimateColour)},
                   plotOptions("rpe-hist", "RPE translation histogram", "RPE (m)", "pose pairs")));
    page_.plot(
        "rpe_rotation_histogram",
        eval::svgLinePlot(
            {histogram(result->rpe.rotation_errors_deg, "pose pairs", "#2ca02c")},
            plotOptions("rpe-rot-hist", "RPE rotation histogram", "RPE (deg)", "pose pairs")));
    std::vector<std::pair<std::string, const Json*>> leaves;
    flatten(doc, "", leaves);
    std::vector<std::vector<HtmlCell>> all;
    for (const auto& [key, value] : leaves) {
      all.push_back({HtmlCell{key, "", ""}, numberCell("eval." + key, *value)});
    }
    page_.raw("<details><summary>Every number of eval --json</summary>\n");
    page_.table({"key", "value"}, all);
    page_.raw("</details>\n");
    return Status::Ok();
  }

  void pluginSection() {
    page_.heading("Plugins", "plugins");
    const Json factors = summary_.value("factors_by_plugin", Json::object());
    const Json times = summary_.value("plugin_time_s", Json::object());
    const Json elements = summary_.value("plugin_elements", Json::object());
    std::set<std::string> names;
    for (const Json* j : {&factors, &times, &elements}) {
      for (auto it = j->begin(); it != j->end(); ++it) names.insert(it.key());
    }
    const std::pair<const Json*, const char*> columns[] = {
        {&factors, "factors"}, {&elements, "elements"}, {&times, "time_s"}};
    std::vector<std::vector<HtmlCell>> rows;
    for (const std::string& name : names) {
      std::vector<HtmlCell> row{HtmlCell{name, "", ""}};
      for (const auto& [j, column] : columns) {
        auto it = j->find(name);
        row.push_back(it != j->end() && it->is_number()
                          ? numberCell("plugins." + name + "." + column, *it)
                          : HtmlCell{"", "", ""});
      }
      const auto t = times.find(name);
      const auto n = elements.find(name);
      if (t != times.end() && n != elements.end() && n->is_number() && n->get<double>() > 0) {
        row.push_back(HtmlCell{fixed(1e3 * t->get<double>() / n->get<double>(), 3), "", ""});
      } else {
        row.push_back(HtmlCell{"", "", ""});
      }
      rows.push_back(std::move(row));
    }
    page_.paragraph(
        "Factors in the final graph by the plugin (or mapper part) that made them; "
        "elements handed to each pose and measurement plugin and the wall time its "
        "process() took on the run loop's thread (background workers not included).");
    page_.table({"plugin", "factors", "elements", "process time (s)", "ms per element"}, rows);
  }

  void optimisationSection() {
    page_.heading("Optimisation", "optimisation");
    std::vector<Eigen::Vector2d> latency, chi2;
    for (const Json& c : summary_.value("history", Json::array())) {
      if (!c.is_object()) continue;
      const double t = c.value("stamp_s", 0.0);
      latency.emplace_back(t, c.value("update_ms", 0.0));
      chi2.emplace_back(t, c.value("chi2", 0.0));
    }
    if (latency.empty()) {
      page_.paragraph("No backend update ran.");
      return;
    }
    const std::size_t max = options_.max_plot_points;
    page_.plot("update_latency",
               eval::svgLinePlot(
                   {{"update", "#ff7f0e", decimate(latency, max)}},
                   plotOptions("latency", "Backend update latency",
                               "data time since the first element (s)", "update wall time (ms)")),
               std::to_string(latency.size()) + " updates (the last is the final batch).");
    page_.plot("chi2",
               eval::svgLinePlot({{"chi2", "#8c564b", decimate(chi2, max)}},
                                 plotOptions("chi2", "chi2 after each update",
                                             "data time since the first element (s)", "chi2")));
  }

  Status mapSection() {
    page_.heading("Map", "map");
    bool any = false;
    for (const fs::path& png : filesWithExtension(dir_, {".png"})) {
      std::error_code ec;
      const auto size = fs::file_size(png, ec);
      if (ec || size > options_.max_image_bytes) {
        page_.paragraph(png.filename().string() + " is not inlined (larger than " +
                        std::to_string(options_.max_image_bytes) + " bytes).");
        continue;
      }
      auto bytes = io::readWholeFile(png);
      if (!bytes.ok()) return bytes.status();
      page_.image(plotName(png), "data:image/png;base64," + base64(*bytes),
                  png.filename().string() +
                      " (the occupancy grid: white free, black occupied, "
                      "grey unknown).");
      any = true;
    }
    for (const fs::path& cloud : filesWithExtension(dir_, {".pcd", ".ply"})) {
      auto points = detail::readMapCloud(cloud);
      if (!points.ok()) return points.status();
      if (points->empty()) {
        page_.paragraph(cloud.filename().string() + " holds no points.");
        continue;
      }
      const detail::TopView view = detail::topView(*points, options_.map_pixels);
      page_.canvasPlot(plotName(cloud), view.image,
                       cloud.filename().string() + ": " + std::to_string(points->size()) +
                           " points seen from above, " + fixed(view.cell_m, 3) +
                           " m per pixel, the highest point per pixel coloured by height (" +
                           fixed(view.z_min, 2) + " m blue to " + fixed(view.z_max, 2) +
                           " m yellow).");
      any = true;
      break;  // the same map in another format adds nothing
    }
    if (!any) {
      page_.paragraph(
          "No map image (*.png, e.g. occupancy_grid) or point-cloud map (*.pcd / "
          "*.ply, pointcloud_map) in the output folder.");
    }
    return Status::Ok();
  }

  void configSection() {
    page_.heading("Config", "config");
    auto text = io::readWholeFile(dir_ / "config.yaml");
    if (!text.ok()) {
      page_.paragraph("No config.yaml in the output folder.");
      return;
    }
    page_.paragraph(
        "The config the run used (command-line overrides applied), as saved in "
        "config.yaml.");
    page_.preformatted("config-yaml", *text);
  }

  fs::path dir_;
  const Json& summary_;
  RunReportOptions options_;
  HtmlPage page_;
  core::Trajectory estimate_;
  std::optional<core::Trajectory> truth_;
};

}  // namespace

Result<core::Trajectory> readSummaryTrajectory(const fs::path& summary_json) {
  auto doc = readSummary(summary_json);
  if (!doc.ok()) return doc.status();
  return trajectoryOf(*doc, summary_json);
}

Result<std::string> renderRunReport(const fs::path& out_dir, const RunReportOptions& options) {
  if (options.max_plot_points < 2) return Status::Error("report: max_plot_points must be >= 2");
  if (options.map_pixels < 16 || options.map_pixels > 4096) {
    return Status::Error("report: map_pixels must be in [16, 4096]");
  }
  auto summary = readSummary(out_dir / "summary.json");
  if (!summary.ok()) return summary.status();
  ReportBuilder builder(out_dir, *summary, options);
  if (Status s = builder.build(); !s) return s;
  return builder.html();
}

Status writeRunReport(const fs::path& out_dir, const fs::path& html,
                      const RunReportOptions& options) {
  auto page = renderRunReport(out_dir, options);
  if (!page.ok()) return page.status();
  return io::writeFileAtomic(html.empty() ? out_dir / "report.html" : html, *page);
}

}  // namespace omnimapper::report
