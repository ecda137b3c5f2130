// summary.json, config.yaml and the HTML report at the end of a run.
#include "omnimapper/runner/run_record.h"

#include <nlohmann/json.hpp>

#include "omnimapper/eval/json_report.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/report/run_report.h"

namespace omnimapper::runner {

using eval::JsonDocument;

namespace {

JsonDocument mapperJson(const core::MapperStatistics& m) {
  JsonDocument o = JsonDocument::object();
  o["commits"] = m.commits;
  o["poses"] = m.poses;
  o["committed_poses"] = m.committed_poses;
  o["factors_added"] = m.factors_added;
  o["factors_committed"] = m.factors_committed;
  o["factors_pending"] = m.factors_pending;
  o["factors_rejected"] = m.factors_rejected;
  o["continuous_factors"] = m.continuous_factors;
  o["null_motion_factors"] = m.null_motion_factors;
  o["splices"] = m.splices;
  o["source_timeouts"] = m.source_timeouts;
  o["invalid_source_answers"] = m.invalid_source_answers;
  o["loop_closures"] = m.loop_closures;
  o["output_errors"] = m.output_errors;
  o["optimisation_time_s"] = m.optimisation_time_s;
  return o;
}

JsonDocument historyJson(const std::vector<CommitRecord>& history) {
  JsonDocument list = JsonDocument::array();
  for (const CommitRecord& c : history) {
    JsonDocument o = JsonDocument::object();
    o["stamp_s"] = c.stamp_s;
    o["wall_s"] = c.wall_s;
    o["update_ms"] = c.update_ms;
    o["chi2"] = c.chi2;
    o["iterations"] = c.iterations;
    o["poses"] = c.poses;
    o["batch"] = c.batch;
    list.push_back(std::move(o));
  }
  return list;
}

JsonDocument trajectoryJson(const core::Trajectory& trajectory) {
  JsonDocument stamps = JsonDocument::array(), poses = JsonDocument::array();
  for (const core::StampedPose3& p : trajectory) {
    stamps.push_back(p.stamp.nanoseconds());
    const Eigen::Vector3d& t = p.pose.translation();
    const Eigen::Quaterniond& q = p.pose.rotation();
    poses.push_back(JsonDocument::array({t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}));
  }
  JsonDocument o = JsonDocument::object();
  o["stamps_ns"] = std::move(stamps);
  o["poses"] = std::move(poses);
  return o;
}

}  // namespace

core::Result<std::string> summaryJson(const RunSummary& s) {
  JsonDocument o = JsonDocument::object();
  o["format"] = "omnimapper run summary";
  o["version"] = 1;
  o["status"] = s.status ? std::string("ok") : s.status.message();
  o["interrupted"] = s.interrupted;
  o["elements_read"] = s.elements_read;
  o["elements_dispatched"] = s.elements_dispatched;
  o["element_errors"] = s.element_errors;
  o["poses"] = s.poses;
  o["factors"] = s.factors;
  o["factors_by_plugin"] = JsonDocument::object();
  for (const auto& [plugin, n] : s.factors_by_plugin) o["factors_by_plugin"][plugin] = n;
  o["plugin_time_s"] = JsonDocument::object();
  for (const auto& [plugin, t] : s.plugin_time_s) o["plugin_time_s"][plugin] = t;
  o["plugin_elements"] = JsonDocument::object();
  for (const auto& [plugin, n] : s.plugin_elements) o["plugin_elements"][plugin] = n;
  o["loop_closures"] = s.loop_closures;
  o["poses_unconnected"] = s.poses_unconnected;
  o["landmarks"] = JsonDocument::object();
  for (const auto& [type, n] : s.landmarks) o["landmarks"][type] = n;
  o["final_chi2"] = s.final_chi2;
  o["optimisation_time_s"] = s.optimisation_time_s;
  o["wall_time_s"] = s.wall_time_s;
  o["peak_memory_kb"] = s.peak_memory_kb ? JsonDocument(*s.peak_memory_kb) : JsonDocument();
  o["raw_peak_bytes"] = s.raw_peak_bytes;
  o["budget_refusals"] = s.budget_refusals;
  o["dataset_time"] = {{"start_ns", s.dataset_time.start.nanoseconds()},
                       {"end_ns", s.dataset_time.end.nanoseconds()}};
  o["mapper"] = mapperJson(s.mapper);
  o["history"] = historyJson(s.history);
  o["output_dir"] = s.output_dir.string();
  o["ground_truth_path"] =
      s.ground_truth_path ? JsonDocument(s.ground_truth_path->string()) : JsonDocument();
  if (s.ground_truth) {
    const RunSummary::GroundTruthReport& g = *s.ground_truth;
    o["ground_truth"] = {{"written", g.written.filename().string()},
                         {"pairs", g.pairs},
                         {"ate_rmse_m", g.ate_rmse_m},
                         {"rpe_rmse_m", g.rpe_rmse_m},
                         {"rpe_rot_deg", g.rpe_rot_deg}};
  } else {
    o["ground_truth"] = nullptr;
  }
  o["ground_truth_error"] = s.ground_truth_error;
  o["trajectory"] = trajectoryJson(s.trajectory);
  JsonDocument loops = JsonDocument::array();
  for (const auto& [a, b] : s.loop_closure_edges) {
    loops.push_back(JsonDocument::array({a.nanoseconds(), b.nanoseconds()}));
  }
  o["loop_closure_edges"] = std::move(loops);
  o["summary_text"] = formatSummary(s);
  return eval::dumpJsonReport(o);
}

core::Status writeRunRecord(const RunSummary& summary, const io::Config& config) {
  const std::filesystem::path dir = summary.output_dir;
  auto json = summaryJson(summary);
  if (!json.ok()) return core::Status::Error((dir / "summary.json").string() + ": " + json.error());
  if (core::Status s = io::writeFileAtomic(dir / "summary.json", *json + "\n"); !s) return s;
  if (core::Status s = io::writeFileAtomic(dir / "config.yaml", io::formatConfig(config)); !s) {
    return s;
  }
  if (!config.output.report) return core::Status::Ok();
  return report::writeRunReport(dir);
}

}  // namespace omnimapper::runner
