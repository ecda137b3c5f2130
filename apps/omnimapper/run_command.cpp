// `omnimapper run CONFIG [--dataset PATH] [--output DIR] [--rate X] [--start S --end S]`:
// a mapping job from a YAML config (runner::runMapping) with a progress bar
// on a terminal (plain periodic lines otherwise) and a summary at the end.
// Ctrl-C (or SIGTERM) stops reading; the mapper still finishes and every
// output is written, then the command exits with 130 (143 for SIGTERM). A
// second signal kills at once.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_common.h"
#include "commands.h"
#include "module_paths.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/plugin_groups.h"
#include "omnimapper/runner/config_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/runner/run_overrides.h"

namespace omnimapper::apps {

namespace {

struct RunArgs {
  std::string config;
  std::vector<std::string> datasets;  ///< --dataset, repeatable
  std::string output;
  std::optional<double> rate;
  std::optional<double> start;
  std::optional<double> end;
  bool fast = false;
  bool quiet = false;
};

// Lock-free, so setting it from the signal handler is async-signal-safe.
std::atomic<bool> g_stop{false};
std::atomic<int> g_signal{0};  ///< the signal that stopped the run, for the exit code
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<int>::is_always_lock_free);

// SIGINT and SIGTERM alike (a service manager or `kill` sends SIGTERM): stop
// reading, finish and write. A second signal of either kind terminates.
extern "C" void onSigint(int signal) {
  g_signal.store(signal);
  g_stop.store(true);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
}

// Progress on stderr: a redrawn bar on a terminal, one line every 5 s otherwise.
class ProgressPrinter {
 public:
  ProgressPrinter() : tty_(::isatty(STDERR_FILENO) == 1) {}
  bool tty() const { return tty_; }

  void operator()(const runner::RunProgress& p) {
    if (!tty_ && !p.done && p.wall_time_s - last_line_ < 5.0) return;
    last_line_ = p.wall_time_s;
    const double t = core::secondsBetween(p.first_stamp, p.stamp);
    const double speed = p.wall_time_s > 0.0 ? t / p.wall_time_s : 0.0;
    char stats[160];
    std::snprintf(stats, sizeof(stats), "t=%.1f s  %zu elements  %zu poses  %.1fx real time", t,
                  p.elements, p.poses, speed);
    if (!tty_) {
      if (p.fraction) {
        std::fprintf(stderr, "progress: %3.0f%%  %s\n", 100.0 * *p.fraction, stats);
      } else {
        std::fprintf(stderr, "progress: %s\n", stats);
      }
      return;
    }
    std::string bar;
    if (p.fraction) {
      constexpr int kWidth = 30;
      const int filled = static_cast<int>(std::lround(*p.fraction * kWidth));
      bar = "[" + std::string(static_cast<std::size_t>(filled), '#') +
            std::string(static_cast<std::size_t>(kWidth - filled), '.') + "] ";
      char pct[8];
      std::snprintf(pct, sizeof(pct), "%3.0f%% ", 100.0 * *p.fraction);
      bar += pct;
    }
    std::fprintf(stderr, "\r\033[K%s%s", bar.c_str(), stats);
    if (p.done) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  bool tty_;
  double last_line_ = -1e300;
};

runner::RunOverrides overridesOf(const RunArgs& a) {
  runner::RunOverrides o;
  for (std::size_t k = 0; k < a.datasets.size(); ++k) {
    if (k == 0) {
      o.dataset = a.datasets[0];
    } else {
      o.extra_datasets.push_back(a.datasets[k]);
    }
  }
  if (!a.output.empty()) o.output_dir = a.output;
  o.rate = a.rate;
  o.fast = a.fast;
  o.start_s = a.start;
  o.end_s = a.end;
  // -v (debug logging, set by main) wins over a quieter config level.
  o.debug_logging = spdlog::default_logger_raw()->should_log(spdlog::level::debug);
  return o;
}

int runRun(const RunArgs& a) {
  auto loaded = runner::loadRunConfig(a.config, overridesOf(a), "command-line");
  if (!loaded.ok()) throw std::runtime_error(loaded.error());
  const io::Config config = std::move(loaded).value();

  // The linked plugins, then the modules the config needs (its own and the
  // stock modules of the types it names).
  core::PluginRegistry registry;
  orThrow(plugins::registerLinkedPlugins(registry));
  core::PluginCatalog catalog = orThrow(openStockCatalog());
  orThrow(runner::loadConfigPlugins(config, registry, catalog));

  ProgressPrinter printer;
  runner::RunControl control;
  control.stop = &g_stop;
  if (!a.quiet) control.on_progress = [&printer](const runner::RunProgress& p) { printer(p); };
  control.progress_period_s = printer.tty() ? 0.2 : 1.0;

  g_stop.store(false);
  g_signal.store(0);
  auto previous = std::signal(SIGINT, onSigint);
  auto previous_term = std::signal(SIGTERM, onSigint);
  auto summary = runner::runMapping(config, registry, control);
  std::signal(SIGINT, previous == SIG_ERR ? SIG_DFL : previous);
  std::signal(SIGTERM, previous_term == SIG_ERR ? SIG_DFL : previous_term);
  if (!summary.ok()) throw std::runtime_error(summary.error());

  std::cout << runner::formatSummary(*summary) << std::flush;
  if (!summary->status) return 1;
  // 128 + signal, the shell's convention: 130 for SIGINT, 143 for SIGTERM.
  return summary->interrupted ? 128 + (g_signal.load() != 0 ? g_signal.load() : SIGINT) : 0;
}

}  // namespace

void registerRunCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "run a mapping job described by a YAML config");
  addRequiredFile(cmd, "config", args->config, "the YAML config (docs/config.md)");
  cmd->add_option("--dataset", args->datasets,
                  "dataset path (overrides dataset.path); repeat it for the config's further "
                  "`datasets:` entries, merged by stamp");
  cmd->add_option("--output", args->output, "output folder (overrides output.dir)");
  cmd->add_option("--rate", args->rate, "playback rate, dataset seconds per wall second")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--fast", args->fast, "as fast as possible (clock.as_fast_as_possible)");
  cmd->add_option("--start", args->start, "window start, dataset seconds (mode: window)");
  cmd->add_option("--end", args->end, "window end, dataset seconds (mode: window)");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress output");
  cmd->callback([args, exit_code]() { *exit_code = runRun(*args); });
}

}  // namespace omnimapper::apps
