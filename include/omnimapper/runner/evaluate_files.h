// evaluateFiles: an estimated trajectory file evaluated against a reference
// file -- the work behind `omnimapper eval GT EST`, callable from any program.
//
//   reference a trajectory  read both (io::readTrajectory: format, KITTI times,
//                           order policy), then eval::evaluate: association,
//                           alignment, APE, RPE, KITTI drift
//   reference .relations    read the relations (Kuemmerle et al.), then
//                           eval::computeRelationError on the estimate
//
// With plot_dir set, the SVG plots are written there (the folder is created):
// trajectory_xy.svg (the estimate moved by the metrics' alignment),
// ape_{translation,rotation}.svg, rpe_{translation,rotation}.svg, or for
// relations relation_{translation,rotation}.svg. Files are written atomically.
//
// What the readers did besides reading (CARMEN stamps spread, poses dropped or
// reordered by the order policy) is passed to on_note, one sentence each
// ("<file>: 3 poses reordered by stamp"), as each file is read.
//
// Errors (Status): unreadable or malformed files (file:line), invalid
// options, an evaluation that fails (no associated poses, no relation with
// poses), a plot that cannot be written.
// Threads: runs on the caller's thread; on_note is called there.
#pragma once

#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/eval/relation_error.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::runner {

enum class ReferenceKind {
  kAuto,        ///< relations when the file name ends in ".relations", else a trajectory
  kTrajectory,  ///< a trajectory file (reference_format)
  kRelations,   ///< a Kuemmerle et al. .relations file
};

struct EvaluateFilesOptions {
  std::filesystem::path reference;  ///< ground truth: a trajectory or a .relations file
  std::filesystem::path estimate;   ///< the evaluated trajectory
  ReferenceKind reference_kind = ReferenceKind::kAuto;
  io::TrajectoryFormat reference_format = io::TrajectoryFormat::kAuto;
  io::TrajectoryFormat estimate_format = io::TrajectoryFormat::kAuto;
  std::filesystem::path reference_times;  ///< KITTI times file of the reference; empty: none
  std::filesystem::path estimate_times;   ///< KITTI times file of the estimate
  io::OrderPolicy order = io::OrderPolicy::kFail;  ///< both files
  eval::EvaluationOptions evaluation;     ///< reference trajectories
  eval::RelationErrorOptions relations;   ///< reference relations
  std::filesystem::path plot_dir;         ///< empty: no plots
  std::function<void(const std::string&)> on_note;  ///< may be empty
  /// True when `reference` is read as relations (reference_kind, else the extension).
  bool referenceIsRelations() const;
};

struct EvaluateFilesReport {
  bool relations = false;                  ///< which of the two results is set
  eval::EvaluationResult evaluation;       ///< reference trajectory
  eval::RelationErrorResult relation_error;  ///< reference relations
  std::vector<std::filesystem::path> plots;  ///< written, in order
};

core::Result<EvaluateFilesReport> evaluateFiles(const EvaluateFilesOptions& options);

/// The flags of `omnimapper eval` by their command-line names, with its
/// defaults, so that every front end that offers them (the CLI, the Python
/// module) turns the same flags into the same options.
struct EvaluateFlags {
  std::string align = "se3";          ///< --align: se3, sim3, origin or none
  double delta = 1.0;                 ///< --delta (RPE)
  std::string delta_unit = "frames";  ///< --delta-unit: frames, m or s
  std::string order = "fail";         ///< --order: fail, skip or reorder (both files)
  double max_diff = 0.01;             ///< --max-diff: association tolerance, seconds
  std::size_t align_first_n = 0;      ///< --align-first-n (0: all pairs)
  bool all_pairs = false;             ///< --all-pairs (RPE)
  double rel_tolerance = 0.1;         ///< --rel-tolerance (RPE --all-pairs in m or s)
  bool pairs_from_gt = false;         ///< --pairs-from-gt (RPE)
  std::string format = "auto";        ///< --format of the estimate
  std::string gt_format = "auto";     ///< --gt-format: a trajectory format, or "relations"
  std::string gt_times;               ///< --gt-times (KITTI); empty: none
  std::string est_times;              ///< --est-times (KITTI); empty: none
  double offset = 0.0;                ///< --offset: seconds added to the estimate's stamps
  bool interpolate = false;           ///< --interpolate (relations)
  std::string plot_dir;               ///< --plot; empty: no plots
};

/// The options `flags` describe; reference, estimate and on_note are left
/// empty for the caller. An error names the value that does not parse.
core::Result<EvaluateFilesOptions> optionsFromFlags(const EvaluateFlags& flags);

/// eval::toJson of the result that is set (one line; an error for a non-finite number).
core::Result<std::string> toJson(const EvaluateFilesReport& report,
                                 const EvaluateFilesOptions& options);
/// eval::formatReport of the result that is set.
std::string formatReport(const EvaluateFilesReport& report, const EvaluateFilesOptions& options);

}  // namespace omnimapper::runner
