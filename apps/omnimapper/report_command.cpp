// `omnimapper report OUT_DIR [-o report.html]`: the HTML run report built from
// the files a run left in OUT_DIR (report::writeRunReport; docs/report.md).
// `omnimapper run` writes the same page itself unless output.report is false.
#include <iostream>
#include <memory>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "omnimapper/report/run_report.h"

namespace omnimapper::apps {

namespace {

struct ReportArgs {
  std::string dir;
  std::string output;
};

int runReport(const ReportArgs& a) {
  const std::filesystem::path html = a.output.empty() ? std::filesystem::path(a.dir) / "report.html"
                                                      : std::filesystem::path(a.output);
  orThrow(report::writeRunReport(a.dir, html));
  std::cout << "wrote " << html.string() << "\n";
  return 0;
}

}  // namespace

void registerReportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = app.add_subcommand(
      "report", "write the self-contained HTML report of a run from its output folder");
  cmd->add_option("out_dir", args->dir, "the run's output folder (holds summary.json)")
      ->required()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--output", args->output, "the HTML file (default: OUT_DIR/report.html)");
  setGuardedCallback(cmd, exit_code, [args] { return runReport(*args); });
}

}  // namespace omnimapper::apps
