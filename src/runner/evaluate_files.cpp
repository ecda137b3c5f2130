// evaluateFiles: read, evaluate, plot.
#include "omnimapper/runner/evaluate_files.h"

#include <system_error>

#include "omnimapper/eval/svg_plot.h"
#include "omnimapper/io/atomic_file.h"

namespace omnimapper::runner {

namespace fs = std::filesystem;
using core::Result;
using core::Status;

namespace {

void note(const EvaluateFilesOptions& o, const std::string& text) {
  if (o.on_note) o.on_note(text);
}

Result<core::Trajectory> readWithNotes(const fs::path& path, io::TrajectoryFormat format,
                                       const fs::path& times, const EvaluateFilesOptions& o) {
  io::TrajectoryReadOptions read;
  read.format = format;
  read.order_policy = o.order;
  read.kitti_times = times;
  io::TrajectoryReadStats stats;
  auto t = io::readTrajectory(path, read, &stats);
  if (!t.ok()) return t;
  const std::string name = path.string();
  if (stats.spread_stamps > 0) {
    note(o, name + ": " + std::to_string(stats.spread_stamps) +
                " equal CARMEN stamps spread over the following gap");
  }
  if (stats.dropped_unsorted + stats.dropped_duplicates > 0) {
    note(o, name + ": dropped " + std::to_string(stats.dropped_unsorted) + " unsorted and " +
                std::to_string(stats.dropped_duplicates) + " duplicate stamps (order policy " +
                io::orderPolicyName(o.order) + ")");
  }
  if (stats.reordered > 0) {
    note(o, name + ": " + std::to_string(stats.reordered) + " poses reordered by stamp");
  }
  return t;
}

// Writes the plots in order, creating the folder first.
class PlotWriter {
 public:
  explicit PlotWriter(const fs::path& dir) : dir_(dir) {}

  Status open() {
    std::error_code ec;
    fs::create_directories(dir_, ec);
    if (ec) {
      return Status::Error("cannot create plot folder '" + dir_.string() + "': " + ec.message());
    }
    return Status::Ok();
  }
  Status write(const std::string& name, const std::string& svg) {
    const fs::path path = dir_ / name;
    if (Status s = io::writeFileAtomic(path, svg); !s) return s;
    written_.push_back(path);
    return Status::Ok();
  }
  std::vector<fs::path> written() && { return std::move(written_); }

 private:
  fs::path dir_;
  std::vector<fs::path> written_;
};

Status writeRelationPlots(PlotWriter& plots, const eval::RelationErrorResult& r) {
  if (Status s = plots.write("relation_translation.svg",
                             eval::errorPlotSvg(r.stamps, r.translation_errors,
                                                "Relation error, translation",
                                                "translation error (m)"));
      !s) {
    return s;
  }
  return plots.write("relation_rotation.svg",
                     eval::errorPlotSvg(r.stamps, r.rotation_errors_deg,
                                        "Relation error, rotation", "rotation error (deg)"));
}

Status writeEvaluationPlots(PlotWriter& plots, const core::Trajectory& gt,
                            const core::Trajectory& est, const eval::EvaluationResult& r,
                            const eval::EvaluationOptions& o) {
  // The whole trajectories, the estimate moved by the same alignment as the metrics.
  std::vector<core::Pose3> gt_poses, est_poses;
  for (const core::StampedPose3& p : gt) gt_poses.push_back(p.pose);
  for (const core::StampedPose3& p : est) est_poses.push_back(r.alignment.apply(p.pose));
  const std::string title =
      std::string("Trajectories (xy), alignment ") + eval::alignmentModeName(o.alignment);
  struct ErrorPlot {
    const char* file;
    const std::vector<core::Timestamp>& stamps;
    const std::vector<double>& errors;
    const char* title;
    const char* axis;
  };
  const ErrorPlot error_plots[] = {
      {"ape_translation.svg", r.ape.stamps, r.ape.translation_errors, "APE, translation",
       "APE (m)"},
      {"ape_rotation.svg", r.ape.stamps, r.ape.rotation_errors_deg, "APE, rotation", "APE (deg)"},
      {"rpe_translation.svg", r.rpe.stamps, r.rpe.translation_errors, "RPE, translation",
       "RPE (m)"},
      {"rpe_rotation.svg", r.rpe.stamps, r.rpe.rotation_errors_deg, "RPE, rotation", "RPE (deg)"},
  };
  if (Status s = plots.write("trajectory_xy.svg", eval::trajectoryPlotSvg(gt_poses, est_poses, title));
      !s) {
    return s;
  }
  for (const ErrorPlot& p : error_plots) {
    if (Status s = plots.write(p.file, eval::errorPlotSvg(p.stamps, p.errors, p.title, p.axis));
        !s) {
      return s;
    }
  }
  return Status::Ok();
}

// Writes the plots `write` makes into o.plot_dir (created first), when it is set.
Status writePlots(const EvaluateFilesOptions& o, EvaluateFilesReport& report,
                  const std::function<Status(PlotWriter&)>& write) {
  if (o.plot_dir.empty()) return Status::Ok();
  PlotWriter plots(o.plot_dir);
  if (Status s = plots.open(); !s) return s;
  if (Status s = write(plots); !s) return s;
  report.plots = std::move(plots).written();
  return Status::Ok();
}

Result<EvaluateFilesReport> evaluateRelations(const EvaluateFilesOptions& o) {
  auto relations = eval::readRelations(o.reference);
  if (!relations.ok()) return relations.status();
  auto est = readWithNotes(o.estimate, o.estimate_format, o.estimate_times, o);
  if (!est.ok()) return est.status();
  auto r = eval::computeRelationError(*est, *relations, o.relations);
  if (!r.ok()) return r.status();
  EvaluateFilesReport report;
  report.relations = true;
  report.relation_error = std::move(r).value();
  if (Status s = writePlots(o, report,
                            [&](PlotWriter& plots) {
                              return writeRelationPlots(plots, report.relation_error);
                            });
      !s) {
    return s;
  }
  return report;
}

Result<EvaluateFilesReport> evaluateTrajectories(const EvaluateFilesOptions& o) {
  auto gt = readWithNotes(o.reference, o.reference_format, o.reference_times, o);
  if (!gt.ok()) return gt.status();
  auto est = readWithNotes(o.estimate, o.estimate_format, o.estimate_times, o);
  if (!est.ok()) return est.status();
  auto r = eval::evaluate(*gt, *est, o.evaluation);
  if (!r.ok()) return r.status();
  EvaluateFilesReport report;
  report.evaluation = std::move(r).value();
  if (Status s = writePlots(o, report,
                            [&](PlotWriter& plots) {
                              return writeEvaluationPlots(plots, *gt, *est, report.evaluation,
                                                          o.evaluation);
                            });
      !s) {
    return s;
  }
  return report;
}

}  // namespace

bool EvaluateFilesOptions::referenceIsRelations() const {
  if (reference_kind == ReferenceKind::kAuto) return reference.extension() == ".relations";
  return reference_kind == ReferenceKind::kRelations;
}

Result<EvaluateFilesReport> evaluateFiles(const EvaluateFilesOptions& options) {
  return options.referenceIsRelations() ? evaluateRelations(options)
                                        : evaluateTrajectories(options);
}

Result<std::string> toJson(const EvaluateFilesReport& report, const EvaluateFilesOptions& options) {
  return report.relations ? eval::toJson(report.relation_error)
                          : eval::toJson(report.evaluation, options.evaluation);
}

std::string formatReport(const EvaluateFilesReport& report, const EvaluateFilesOptions& options) {
  return report.relations ? eval::formatReport(report.relation_error)
                          : eval::formatReport(report.evaluation, options.evaluation);
}

Result<EvaluateFilesOptions> optionsFromFlags(const EvaluateFlags& f) {
  EvaluateFilesOptions o;
  if (f.gt_format == "relations") {
    o.reference_kind = ReferenceKind::kRelations;
  } else {
    auto format = io::parseTrajectoryFormat(f.gt_format);
    if (!format.ok()) return format.status();
    o.reference_format = *format;
    // "auto" also decides between a trajectory and relations (by the extension).
    if (o.reference_format != io::TrajectoryFormat::kAuto)
      o.reference_kind = ReferenceKind::kTrajectory;
  }
  auto format = io::parseTrajectoryFormat(f.format);
  auto order = io::parseOrderPolicy(f.order);
  auto align = eval::parseAlignmentMode(f.align);
  auto unit = eval::parseDeltaUnit(f.delta_unit);
  if (!format.ok()) return format.status();
  if (!order.ok()) return order.status();
  if (!align.ok()) return align.status();
  if (!unit.ok()) return unit.status();
  o.estimate_format = *format;
  o.reference_times = f.gt_times;
  o.estimate_times = f.est_times;
  o.order = *order;
  eval::EvaluationOptions& e = o.evaluation;
  e.alignment = *align;
  e.align_first_n = f.align_first_n;
  e.association.max_diff_s = f.max_diff;
  e.association.offset_s = f.offset;
  e.rpe.delta = f.delta;
  e.rpe.unit = *unit;
  e.rpe.all_pairs = f.all_pairs;
  e.rpe.rel_tolerance = f.rel_tolerance;
  e.rpe.pairs_from_reference = f.pairs_from_gt;
  o.relations.max_diff_s = f.max_diff;
  o.relations.interpolate = f.interpolate;
  o.relations.offset_s = f.offset;
  o.plot_dir = f.plot_dir;
  return o;
}

}  // namespace omnimapper::runner
