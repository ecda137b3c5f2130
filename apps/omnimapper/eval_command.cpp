// `omnimapper eval GT EST`: evaluate an estimated trajectory against ground truth
// (APE with alignment, RPE over a fixed delta, KITTI drift) or, when GT is a
// Kümmerle et al. `.relations` file, the relation error of EST. Prints a table,
// or one JSON object with --json; --plot DIR writes SVG plots.
#include <filesystem>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <system_error>

#include "commands.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/eval/relation_error.h"
#include "omnimapper/eval/svg_plot.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::apps {

namespace {

struct EvalArgs {
  std::string gt;
  std::string est;
  std::string align = "se3";
  std::size_t align_first_n = 0;
  double delta = 1.0;
  std::string delta_unit = "frames";
  bool all_pairs = false;
  double rel_tolerance = 0.1;
  bool pairs_from_gt = false;
  std::string format = "auto";
  std::string gt_format = "auto";
  std::string gt_times;
  std::string est_times;
  std::string order = "fail";
  double max_diff = 0.01;
  double offset = 0.0;
  bool interpolate = false;
  bool json = false;
  std::string plot_dir;
};

template <typename T>
T orThrow(core::Result<T> r) {
  if (!r.ok()) {
    throw std::runtime_error(r.error());
  }
  return std::move(r).value();
}
void orThrow(const core::Status& s) {
  if (!s.ok()) {
    throw std::runtime_error(s.message());
  }
}

bool isRelationsFile(const EvalArgs& a) {
  return a.gt_format == "relations" ||
         (a.gt_format == "auto" && std::filesystem::path(a.gt).extension() == ".relations");
}

core::Trajectory load(const std::string& path, const std::string& format, const std::string& times,
                      const EvalArgs& a) {
  io::TrajectoryReadOptions o;
  o.format = orThrow(io::parseTrajectoryFormat(format));
  o.order_policy = orThrow(io::parseOrderPolicy(a.order));
  o.kitti_times = times;
  io::TrajectoryReadStats stats;
  core::Trajectory t = orThrow(io::readTrajectory(path, o, &stats));
  // Notes go to stderr so that --json output stays one object on stdout.
  if (stats.spread_stamps > 0) {
    std::cerr << "note: " << path << ": " << stats.spread_stamps
              << " equal CARMEN stamps spread over the following gap\n";
  }
  if (stats.dropped_unsorted + stats.dropped_duplicates > 0) {
    std::cerr << "note: " << path << ": dropped " << stats.dropped_unsorted << " unsorted and "
              << stats.dropped_duplicates << " duplicate stamps (order policy " << a.order << ")\n";
  }
  if (stats.reordered > 0) {
    std::cerr << "note: " << path << ": " << stats.reordered << " poses reordered by stamp\n";
  }
  return t;
}

void writePlot(const std::filesystem::path& dir, const std::string& name, const std::string& svg) {
  orThrow(io::writeFileAtomic(dir / name, svg));
}

void makePlotDir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) {
    throw std::runtime_error("cannot create plot folder '" + dir + "': " + ec.message());
  }
}

int runRelations(const EvalArgs& a) {
  const std::vector<eval::Relation> relations = orThrow(eval::readRelations(a.gt));
  const core::Trajectory est = load(a.est, a.format, a.est_times, a);
  eval::RelationErrorOptions o;
  o.max_diff_s = a.max_diff;
  o.interpolate = a.interpolate;
  const eval::RelationErrorResult r = orThrow(eval::computeRelationError(est, relations, o));
  if (!a.plot_dir.empty()) {
    makePlotDir(a.plot_dir);
    writePlot(a.plot_dir, "relation_translation.svg",
              eval::errorPlotSvg(r.stamps, r.translation_errors, "Relation error, translation",
                                 "translation error (m)"));
    writePlot(a.plot_dir, "relation_rotation.svg",
              eval::errorPlotSvg(r.stamps, r.rotation_errors_deg, "Relation error, rotation",
                                 "rotation error (deg)"));
  }
  std::cout << (a.json ? eval::toJson(r) + "\n" : eval::formatReport(r));
  return 0;
}

int runEval(const EvalArgs& a) {
  if (isRelationsFile(a)) {
    return runRelations(a);
  }
  const core::Trajectory gt = load(a.gt, a.gt_format, a.gt_times, a);
  const core::Trajectory est = load(a.est, a.format, a.est_times, a);
  eval::EvaluationOptions o;
  o.association.max_diff_s = a.max_diff;
  o.association.offset_s = a.offset;
  o.alignment = orThrow(eval::parseAlignmentMode(a.align));
  o.align_first_n = a.align_first_n;
  o.rpe.delta = a.delta;
  o.rpe.unit = orThrow(eval::parseDeltaUnit(a.delta_unit));
  o.rpe.all_pairs = a.all_pairs;
  o.rpe.rel_tolerance = a.rel_tolerance;
  o.rpe.pairs_from_reference = a.pairs_from_gt;
  const eval::EvaluationResult r = orThrow(eval::evaluate(gt, est, o));
  if (!a.plot_dir.empty()) {
    makePlotDir(a.plot_dir);
    // The whole trajectories, the estimate moved by the same alignment as the metrics.
    std::vector<core::Pose3> gt_poses, est_poses;
    for (const core::StampedPose3& p : gt) {
      gt_poses.push_back(p.pose);
    }
    for (const core::StampedPose3& p : est) {
      est_poses.push_back(r.alignment.apply(p.pose));
    }
    writePlot(a.plot_dir, "trajectory_xy.svg",
              eval::trajectoryPlotSvg(gt_poses, est_poses,
                                      std::string("Trajectories (xy), alignment ") +
                                          eval::alignmentModeName(o.alignment)));
    writePlot(
        a.plot_dir, "ape_translation.svg",
        eval::errorPlotSvg(r.ape.stamps, r.ape.translation_errors, "APE, translation", "APE (m)"));
    writePlot(
        a.plot_dir, "ape_rotation.svg",
        eval::errorPlotSvg(r.ape.stamps, r.ape.rotation_errors_deg, "APE, rotation", "APE (deg)"));
    writePlot(
        a.plot_dir, "rpe_translation.svg",
        eval::errorPlotSvg(r.rpe.stamps, r.rpe.translation_errors, "RPE, translation", "RPE (m)"));
    writePlot(
        a.plot_dir, "rpe_rotation.svg",
        eval::errorPlotSvg(r.rpe.stamps, r.rpe.rotation_errors_deg, "RPE, rotation", "RPE (deg)"));
  }
  std::cout << (a.json ? eval::toJson(r, o) + "\n" : eval::formatReport(r, o));
  return 0;
}

}  // namespace

void registerEvalCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Evaluate an estimated trajectory against ground truth (APE, RPE, KITTI drift) "
      "or a .relations file (Kuemmerle et al. relation error)");
  cmd->add_option("gt", args->gt, "ground truth: a trajectory file, or a .relations file")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("est", args->est, "estimated trajectory file")
      ->required()
      ->check(CLI::ExistingFile);
  const auto formats =
      CLI::IsMember({"auto", "tum", "kitti", "euroc", "carmen", "g2o", "kaist"});
  cmd->add_option("--format", args->format,
                  "format of EST: auto (from content), tum, kitti, "
                  "euroc, carmen, g2o or kaist (KAIST Urban global_pose.csv)")
      ->check(formats);
  cmd->add_option("--gt-format", args->gt_format,
                  "format of GT: as --format, or relations (auto: by the .relations extension)")
      ->check(CLI::IsMember(
          {"auto", "tum", "kitti", "euroc", "carmen", "g2o", "kaist", "relations"}));
  cmd->add_option("--gt-times", args->gt_times, "KITTI times file of GT (else pose i is i s)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--est-times", args->est_times, "KITTI times file of EST")
      ->check(CLI::ExistingFile);
  cmd->add_option("--order", args->order,
                  "unsorted or duplicate stamps in a file: fail, skip or reorder")
      ->check(CLI::IsMember({"fail", "skip", "reorder"}));
  cmd->add_option("--align", args->align,
                  "alignment of EST onto GT: se3 or sim3 (Umeyama), origin (first poses), none")
      ->check(CLI::IsMember({"se3", "sim3", "none", "origin"}))
      ->capture_default_str();
  cmd->add_option("--align-first-n", args->align_first_n,
                  "fit the alignment on the first N associated poses (0: all)");
  cmd->add_option("--delta", args->delta, "RPE delta")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--delta-unit", args->delta_unit, "RPE delta unit: m, s or frames")
      ->check(CLI::IsMember({"m", "s", "frames"}))
      ->capture_default_str();
  cmd->add_flag("--all-pairs", args->all_pairs,
                "RPE over all pairs at distance delta, not consecutive non-overlapping ones");
  cmd->add_option("--rel-tolerance", args->rel_tolerance,
                  "RPE --all-pairs in m or s: accepted relative deviation from delta")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--pairs-from-gt", args->pairs_from_gt,
                "choose the RPE pairs on GT's poses instead of EST's (evo --pairs_from_reference)");
  cmd->add_option("--max-diff", args->max_diff,
                  "largest time difference of associated poses, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--offset", args->offset, "time offset added to EST's stamps, seconds");
  cmd->add_flag("--interpolate", args->interpolate,
                "relations: interpolate EST's poses at the relation stamps");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_option("--plot", args->plot_dir, "write SVG plots into this folder");
  cmd->callback([args, exit_code]() {
    try {
      *exit_code = runEval(*args);
    } catch (const std::exception& e) {
      std::cerr << "omnimapper eval: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace omnimapper::apps
