// `omnimapper compare CONFIG... --dataset D... [-o DIR]`: every config on every
// dataset, evaluated against ground truth, in one Markdown and one CSV table
// plus an overlay plot per dataset (runner::runCompare; docs/compare.md).
// One line per run on stderr as it ends; the Markdown table on stdout at the
// end. Exit code 1 only when every run failed.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/eval/rpe.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/compare.h"

namespace omnimapper::apps {

namespace {

struct CompareArgs {
  std::vector<std::string> configs;
  std::vector<std::string> datasets;
  std::vector<std::string> ground_truths;
  std::string output = "omnimapper_compare";
  std::string align = "se3";
  double delta = 1.0;
  std::string delta_unit = "frames";
  std::string order = "fail";
  double max_diff = 0.01;
  std::string log_level = "warn";
};

template <typename T>
T orThrow(core::Result<T> r) {
  if (!r.ok()) throw std::runtime_error(r.error());
  return std::move(r).value();
}

std::string metres(const std::optional<double>& v) {
  if (!v) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3f m", *v);
  return buf;
}

int runCompareCommand(const CompareArgs& a) {
  runner::CompareOptions o;
  for (const std::string& c : a.configs) o.configs.emplace_back(c);
  for (const std::string& d : a.datasets) o.datasets.emplace_back(d);
  // "auto" keeps the reader's ground truth for that dataset.
  for (const std::string& g : a.ground_truths) o.ground_truths.emplace_back(g == "auto" ? "" : g);
  o.output_dir = a.output;
  o.evaluation.alignment = orThrow(eval::parseAlignmentMode(a.align));
  o.evaluation.rpe.delta = a.delta;
  o.evaluation.rpe.unit = orThrow(eval::parseDeltaUnit(a.delta_unit));
  o.evaluation.association.max_diff_s = a.max_diff;
  o.ground_truth_order = orThrow(io::parseOrderPolicy(a.order));
  // -v (debug logging, set by main) wins over --log-level.
  o.log_level =
      spdlog::default_logger_raw()->should_log(spdlog::level::debug) ? "debug" : a.log_level;
  const std::size_t total = o.configs.size() * o.datasets.size();
  std::size_t done = 0;
  o.on_row = [&done, total](const runner::CompareRow& r) {
    std::cerr << '[' << ++done << '/' << total << "] " << r.dataset << " / " << r.config << ": "
              << (r.ok ? "ok, ATE " + metres(r.ate_rmse_m) : r.status) << '\n';
  };

  core::PluginRegistry registry;
  if (core::Status s = plugins::registerBuiltinPlugins(registry); !s) {
    throw std::runtime_error(s.message());
  }
  const runner::CompareResult result = orThrow(runner::runCompare(o, registry));
  std::cout << runner::compareMarkdown(result.rows, o) << "\nwrote " << result.markdown.string()
            << ", " << result.csv.string() << " and " << result.overlays.size()
            << " overlay plot(s)\n";
  if (result.succeeded() == 0) {
    std::cerr << "omnimapper compare: every run failed\n";
    return 1;
  }
  return 0;
}

}  // namespace

void registerCompareCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "run each config on each dataset, evaluate against ground truth, and write "
      "compare.md, compare.csv and one overlay.svg per dataset");
  cmd->add_option("configs", args->configs, "YAML run configs (docs/config.md)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--dataset", args->datasets,
                  "dataset path, repeatable; replaces each config's dataset.path (the config's "
                  "reader type must read it)")
      ->required()
      ->expected(1, -1);
  cmd->add_option("--ground-truth", args->ground_truths,
                  "reference trajectory per dataset, in --dataset order ('auto': the reader's); "
                  "default: the reader's ground truth")
      ->expected(1, -1);
  cmd->add_option("-o,--output", args->output,
                  "output folder: compare.md, compare.csv, <dataset>/overlay.svg, "
                  "<dataset>/<config>/ (run outputs)")
      ->capture_default_str();
  cmd->add_option("--align", args->align, "alignment of each estimate onto the ground truth")
      ->check(CLI::IsMember({"se3", "sim3", "none"}))
      ->capture_default_str();
  cmd->add_option("--delta", args->delta, "RPE delta")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--delta-unit", args->delta_unit, "RPE delta unit: m, s or frames")
      ->check(CLI::IsMember({"m", "s", "frames"}))
      ->capture_default_str();
  cmd->add_option("--order", args->order,
                  "unsorted or duplicate stamps in a ground-truth file: fail, skip or reorder "
                  "(CARMEN logs need reorder)")
      ->check(CLI::IsMember({"fail", "skip", "reorder"}))
      ->capture_default_str();
  cmd->add_option("--max-diff", args->max_diff,
                  "largest time difference of associated poses, seconds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--log-level", args->log_level,
                  "log level of the runs (replaces each config's logging.level)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  cmd->callback([args, exit_code]() {
    try {
      *exit_code = runCompareCommand(*args);
    } catch (const std::exception& e) {
      std::cerr << "omnimapper compare: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace omnimapper::apps
