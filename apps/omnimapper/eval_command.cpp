// `omnimapper eval GT EST`: evaluate an estimated trajectory against ground truth
// (APE with alignment, RPE over a fixed delta, KITTI drift) or, when GT is a
// Kümmerle et al. `.relations` file, the relation error of EST
// (runner::evaluateFiles). Prints a table, or one JSON object with --json;
// --plot DIR writes SVG plots.
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "omnimapper/runner/evaluate_files.h"

namespace omnimapper::apps {

namespace {

struct EvalArgs {
  std::string gt;
  std::string est;
  EvaluationArgs common;        ///< --align, --delta, --delta-unit, --order, --max-diff
  runner::EvaluateFlags flags;  ///< every other flag binds here directly
  bool json = false;
};

runner::EvaluateFilesOptions optionsOf(const EvalArgs& a) {
  runner::EvaluateFlags f = a.flags;
  f.align = a.common.align;
  f.delta = a.common.delta;
  f.delta_unit = a.common.delta_unit;
  f.order = a.common.order;
  f.max_diff = a.common.max_diff;
  runner::EvaluateFilesOptions o = orThrow(runner::optionsFromFlags(f));
  o.reference = a.gt;
  o.estimate = a.est;
  // Notes go to stderr so that --json output stays one object on stdout.
  o.on_note = [](const std::string& note) { std::cerr << "note: " << note << "\n"; };
  return o;
}

int runEval(const EvalArgs& a) {
  const runner::EvaluateFilesOptions o = optionsOf(a);
  const runner::EvaluateFilesReport r = orThrow(runner::evaluateFiles(o));
  std::cout << (a.json ? orThrow(runner::toJson(r, o)) + "\n" : runner::formatReport(r, o));
  return 0;
}

}  // namespace

void registerEvalCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval",
      "Evaluate an estimated trajectory against ground truth (APE, RPE, KITTI drift) "
      "or a .relations file (Kuemmerle et al. relation error)");
  addRequiredFile(cmd, "gt", args->gt, "ground truth: a trajectory file, or a .relations file");
  addRequiredFile(cmd, "est", args->est, "estimated trajectory file");
  const auto formats = CLI::IsMember({"auto", "tum", "kitti", "euroc", "carmen", "g2o", "kaist"});
  cmd->add_option("--format", args->flags.format,
                  "format of EST: auto (from content), tum, kitti, "
                  "euroc, carmen, g2o or kaist (KAIST Urban global_pose.csv)")
      ->check(formats);
  cmd->add_option("--gt-format", args->flags.gt_format,
                  "format of GT: as --format, or relations (auto: by the .relations extension)")
      ->check(
          CLI::IsMember({"auto", "tum", "kitti", "euroc", "carmen", "g2o", "kaist", "relations"}));
  cmd->add_option("--gt-times", args->flags.gt_times, "KITTI times file of GT (else pose i is i s)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--est-times", args->flags.est_times, "KITTI times file of EST")
      ->check(CLI::ExistingFile);
  addEvaluationArgs(cmd, &args->common,
                    {"alignment of EST onto GT: se3 or sim3 (Umeyama), origin (first poses), none",
                     {"se3", "sim3", "none", "origin"},
                     "unsorted or duplicate stamps in a file: fail, skip or reorder"});
  cmd->add_option("--align-first-n", args->flags.align_first_n,
                  "fit the alignment on the first N associated poses (0: all)");
  cmd->add_flag("--all-pairs", args->flags.all_pairs,
                "RPE over all pairs at distance delta, not consecutive non-overlapping ones");
  cmd->add_option("--rel-tolerance", args->flags.rel_tolerance,
                  "RPE --all-pairs in m or s: accepted relative deviation from delta")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--pairs-from-gt", args->flags.pairs_from_gt,
                "choose the RPE pairs on GT's poses instead of EST's (evo --pairs_from_reference)");
  cmd->add_option("--offset", args->flags.offset,
                  "time offset added to EST's stamps, seconds (trajectories and relations)");
  cmd->add_flag("--interpolate", args->flags.interpolate,
                "relations: interpolate EST's poses at the relation stamps");
  cmd->add_flag("--json", args->json, "print one JSON object");
  cmd->add_option("--plot", args->flags.plot_dir, "write SVG plots into this folder");
  setGuardedCallback(cmd, exit_code, [args] { return runEval(*args); });
}

}  // namespace omnimapper::apps
