// runCompare: every run configuration on every dataset, each run evaluated
// against the dataset's ground truth, summarised in one table -- the library
// behind `omnimapper compare` (docs/compare.md).
//
// For each dataset D (in order) and each config C (in order):
//   * C is loaded and overridden as `omnimapper run C --dataset D --output
//     OUT/<dataset>/<config> --fast` would: dataset.path = D (the reader type
//     and its params stay C's, so every config must use a reader that can read
//     D), output.dir = OUT/<dataset>/<config>, clock.as_fast_as_possible =
//     true (the real-time factor measures processing speed, not pacing), and
//     logging.level = log_level when that is set.
//   * runMapping runs it; its final trajectory (RunSummary::trajectory) is the
//     estimate, so nothing is re-read from the output files.
//   * The ground truth is ground_truths[i] when given and not empty, else the
//     reader's DatasetReader::groundTruthPath(); it is read with
//     io::readTrajectory (format detected, order policy ground_truth_order).
//     With neither, the accuracy columns are "n/a" with a note: not an error.
//   * eval::evaluate(gt, estimate, evaluation) gives ATE, RPE and KITTI drift.
// Then OUT/<dataset>/overlay.svg shows the ground truth and every config's
// estimate, each moved by its own alignment (unaligned without ground truth).
// At the end OUT/compare.md and OUT/compare.csv hold one row per run, and
// OUT/compare.html the table with every overlay (each run's own report is
// OUT/<dataset>/<config>/report.html, written by runMapping). Every
// file is written atomically (io::writeFileAtomic).
//
// Errors: a run that cannot be set up (bad config, unknown plugin, reader
// error on open), fails at run time, or whose evaluation fails (ground truth
// unreadable, no associated poses) is a row whose status is the error; the
// comparison goes on. runCompare itself fails only for invalid options or
// when an output file or folder cannot be written. CompareResult::succeeded()
// counts the rows that are ok (the CLI exits non-zero when it is 0).
//
// Names: <dataset> is the last component of D without its extension, and
// <config> the config file's stem, with characters other than [A-Za-z0-9._-]
// replaced by '_'; a repeated name gets "-2", "-3", ... in order.
//
// Peak memory: the runs share this process, so its VmHWM is reset before
// each run (resetPeakResident); where that fails the column is the peak so
// far and the row says so in its note.
//
// Threads: runs on the caller's thread; on_row is called there after each run.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::runner {

/// One run: one config on one dataset. Optional numbers are absent when they
/// could not be computed (printed "n/a"); the drift is absent and
/// `drift_too_short` set when the evaluation ran but the ground-truth path is
/// shorter than every KITTI segment length (printed blank).
struct CompareRow {
  std::string dataset;  ///< name: the folder under the output folder
  std::string config;   ///< name: the folder under the dataset's
  std::filesystem::path dataset_path;
  std::filesystem::path config_path;
  std::filesystem::path output_dir;    ///< where the run's output plugins wrote
  std::filesystem::path ground_truth;  ///< the file evaluated against; empty: none
  bool ok = false;                     ///< run and evaluation succeeded (also without ground truth)
  std::string status = "ok";           ///< "ok" or the error
  std::string note;                  ///< e.g. "no ground truth"; empty when there is nothing to say
  std::size_t poses = 0;             ///< poses of the estimated trajectory
  std::optional<double> ate_rmse_m;  ///< APE translation RMSE after alignment, metres
  std::optional<double> ate_max_m;
  std::optional<double> rpe_trans_rmse_m;
  std::optional<double> rpe_rot_rmse_deg;
  std::optional<double> drift_percent;       ///< KITTI translation drift, %
  std::optional<double> drift_deg_per_100m;  ///< KITTI rotation drift
  bool drift_too_short = false;
  std::optional<double> runtime_s;        ///< wall time of runMapping, set-up included
  std::optional<double> realtime_factor;  ///< dataset span read / runtime_s
  std::optional<double> peak_memory_mib;  ///< peak resident set during the run
  std::optional<std::size_t> loop_closures;
};

struct CompareOptions {
  std::vector<std::filesystem::path> configs;  ///< YAML run configs; at least one
  std::vector<std::filesystem::path>
      datasets;  ///< at least one; replaces each config's dataset.path
  /// Empty, or exactly one entry per dataset (same order); an empty entry
  /// means the reader's groundTruthPath().
  std::vector<std::filesystem::path> ground_truths;
  std::filesystem::path output_dir = "omnimapper_compare";
  eval::EvaluationOptions evaluation;  ///< alignment (default se3), RPE delta, association
  io::OrderPolicy ground_truth_order = io::OrderPolicy::kFail;  ///< CARMEN logs need kReorder
  std::string log_level;  ///< overrides every config's logging.level when not empty
  std::function<void(const CompareRow&)> on_row;  ///< after each run

  /// OK, or what is wrong (no config, no dataset, ground-truth count, evaluation options).
  core::Status validate() const;
};

struct CompareResult {
  std::vector<CompareRow> rows;                 ///< dataset-major, in the order of the options
  std::filesystem::path markdown;               ///< OUT/compare.md
  std::filesystem::path csv;                    ///< OUT/compare.csv
  std::vector<std::filesystem::path> overlays;  ///< OUT/<dataset>/overlay.svg, one per dataset
  /// OUT/compare.html: the table and every dataset's overlay in one page (report::HtmlPage).
  std::filesystem::path html;
  /// Rows whose status is ok.
  std::size_t succeeded() const;
};

/// Runs the comparison the options describe with the plugins `registry` knows.
core::Result<CompareResult> runCompare(const CompareOptions& options,
                                       const core::PluginRegistry& registry);

/// The Markdown document (title, options, table, notes, overlay links) for `rows`.
std::string compareMarkdown(const std::vector<CompareRow>& rows, const CompareOptions& options);

/// RFC 4180 CSV with a header line: dataset, config, poses, ate_rmse_m,
/// ate_max_m, rpe_trans_rmse_m, rpe_rot_rmse_deg, drift_percent,
/// drift_deg_per_100m, runtime_s, realtime_factor, peak_memory_mib,
/// loop_closures, status, note. Numbers in full precision; "n/a" and blank
/// as in CompareRow.
std::string compareCsv(const std::vector<CompareRow>& rows);

}  // namespace omnimapper::runner
