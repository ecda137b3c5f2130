// RunOverrides: the changes `omnimapper run` (its flags) and runCompare make
// to a loaded run config before runMapping, in one place so that both apply
// them the same way.
//
// Paths are taken as given (relative to the working directory, not to the
// config file). Threads: pure functions.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/io/config.h"

namespace omnimapper::runner {

struct RunOverrides {
  std::optional<std::filesystem::path> dataset;     ///< dataset.path
  /// Paths of the config's further datasets (extra_datasets[k].path, from
  /// `run --dataset A --dataset B ...`); more than the config has is an error.
  std::vector<std::filesystem::path> extra_datasets;
  std::optional<std::filesystem::path> output_dir;  ///< output.dir
  /// clock.rate (dataset seconds per wall second, > 0); also clears
  /// clock.as_fast_as_possible.
  std::optional<double> rate;
  bool fast = false;  ///< sets clock.as_fast_as_possible (after `rate`)
  /// Either switches dataset.mode to the time window and sets its start / end (seconds).
  std::optional<double> start_s;
  std::optional<double> end_s;
  std::string log_level;       ///< replaces logging.level when not empty
  bool debug_logging = false;  ///< raises logging.level to debug unless it is trace (CLI -v)
};

/// Applies `overrides` to `config` in the order of the fields above, then
/// validates it; an error reads "after the <origin> overrides: <what>".
core::Status applyOverrides(const RunOverrides& overrides, const std::string& origin,
                            io::Config* config);

/// io::loadConfig(path), then applyOverrides.
core::Result<io::Config> loadRunConfig(const std::filesystem::path& path,
                                       const RunOverrides& overrides, const std::string& origin);

}  // namespace omnimapper::runner
