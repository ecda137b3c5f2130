// The run report: one self-contained HTML page (html_page.h) about a mapping
// run, built only from the files the run left in its output folder -- what
// `omnimapper report OUT` and the end of `omnimapper run` (output.report)
// write as OUT/report.html. docs/report.md describes the page.
//
//   OUT/summary.json    required (runner/run_record.h): counters, history,
//                       per-plugin factors and times, trajectory, loop closures
//   OUT/config.yaml     the config used, shown as text (optional)
//   OUT/ground_truth.tum  the reference in the trajectory's frame (optional):
//                       with it, the accuracy section (APE over time and over
//                       distance, RPE histograms, every number of `omnimapper
//                       eval --json OUT/ground_truth.tum OUT/trajectory.tum`)
//   OUT/*.png           images such as the occupancy grid (optional), inlined
//   OUT/*.pcd, *.ply    a point-cloud map (optional), drawn as a top view
//                       (highest point per cell, coloured by height)
//
// Plots are decimated to RunReportOptions::max_plot_points points per series;
// the numbers are computed from every pose.
//
// Errors: summary.json missing or malformed (naming the file and what was
// expected), an unreadable ground truth or map file (naming it). A missing
// optional file is a note on the page, not an error.
// Threads: pure functions of the folder's files.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/data/trajectory.h"

namespace omnimapper::report {

struct RunReportOptions {
  /// Most points drawn per series (trajectories, errors over time); >= 2.
  std::size_t max_plot_points = 3000;
  /// Longest side of the point-cloud top view, pixels; [16, 4096].
  int map_pixels = 600;
  /// Largest image file inlined, bytes (a larger one is a note).
  std::size_t max_image_bytes = 4u << 20;
};

/// The report's HTML for the run in `out_dir`.
core::Result<std::string> renderRunReport(const std::filesystem::path& out_dir,
                                          const RunReportOptions& options = RunReportOptions());

/// renderRunReport written atomically to `html` (empty: out_dir/report.html).
core::Status writeRunReport(const std::filesystem::path& out_dir,
                            const std::filesystem::path& html = {},
                            const RunReportOptions& options = RunReportOptions());

/// The final trajectory stored in OUT/summary.json (exact stamps and poses).
core::Result<core::Trajectory> readSummaryTrajectory(const std::filesystem::path& summary_json);

}  // namespace omnimapper::report
