// `omnimapper compare CONFIG... --dataset D... [-o DIR]`: every config on every
// dataset, evaluated against ground truth, in one Markdown and one CSV table
// plus an overlay plot per dataset (runner::runCompare; docs/compare.md).
// One line per run on stderr as it ends; the Markdown table on stdout at the
// end. Exit code 1 only when every run failed.
#include <spdlog/spdlog.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "module_paths.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/runner/config_plugins.h"
#include "omnimapper/runner/compare.h"

namespace omnimapper::apps {

namespace {

struct CompareArgs {
  std::vector<std::string> configs;
  std::vector<std::string> datasets;
  std::vector<std::string> ground_truths;
  std::string output = "omnimapper_compare";
  EvaluationArgs common;
  std::string log_level = "warn";
};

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
  o.evaluation = toEvaluationOptions(a.common);
  o.ground_truth_order = orderPolicyOf(a.common);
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
  orThrow(plugins::registerLinkedPlugins(registry));
  core::PluginCatalog catalog = orThrow(openStockCatalog());
  // Each config's modules; a config that does not load is runCompare's
  // error to report, with its row.
  for (const auto& path : o.configs) {
    if (auto config = io::loadConfig(path); config.ok()) {
      orThrow(runner::loadConfigPlugins(*config, registry, catalog));
    }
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
  addRequiredFile(cmd, "configs", args->configs, "YAML run configs (docs/config.md)");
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
  addEvaluationArgs(cmd, &args->common,
                    {"alignment of each estimate onto the ground truth",
                     {"se3", "sim3", "none"},
                     "unsorted or duplicate stamps in a ground-truth file: fail, skip or reorder "
                     "(CARMEN logs need reorder)"});
  cmd->add_option("--log-level", args->log_level,
                  "log level of the runs (replaces each config's logging.level)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}))
      ->capture_default_str();
  setGuardedCallback(cmd, exit_code, [args] { return runCompareCommand(*args); });
}

}  // namespace omnimapper::apps
