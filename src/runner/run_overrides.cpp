#include "omnimapper/runner/run_overrides.h"

namespace omnimapper::runner {

core::Status applyOverrides(const RunOverrides& o, const std::string& origin,
                            io::Config* config) {
  if (o.dataset) config->dataset.path = *o.dataset;
  if (o.extra_datasets.size() > config->extra_datasets.size()) {
    return core::Status::Error(
        origin + ": " + std::to_string(o.extra_datasets.size() + 1) +
        " dataset paths given, but the config lists " +
        std::to_string(config->extra_datasets.size() + 1) +
        " dataset(s); list each one's type under `datasets:` (docs/config.md)");
  }
  for (std::size_t k = 0; k < o.extra_datasets.size(); ++k) {
    config->extra_datasets[k].path = o.extra_datasets[k];
  }
  if (o.output_dir) config->output.dir = *o.output_dir;
  if (o.rate) {
    config->clock.rate = *o.rate;
    config->clock.as_fast_as_possible = false;
  }
  if (o.fast) config->clock.as_fast_as_possible = true;
  if (!o.log_level.empty()) config->logging.level = o.log_level;
  if (o.debug_logging && config->logging.level != "trace") config->logging.level = "debug";
  if (o.start_s || o.end_s) {
    config->dataset.mode = core::ReadMode::kTimeWindow;
    if (o.start_s) config->dataset.start_s = *o.start_s;
    if (o.end_s) config->dataset.end_s = *o.end_s;
  }
  if (core::Status s = config->validate(); !s) {
    return core::Status::Error("after the " + origin + " overrides: " + s.message());
  }
  return core::Status::Ok();
}

core::Result<io::Config> loadRunConfig(const std::filesystem::path& path,
                                       const RunOverrides& overrides, const std::string& origin) {
  auto loaded = io::loadConfig(path);
  if (!loaded.ok()) return loaded.status();
  io::Config config = std::move(loaded).value();
  if (core::Status s = applyOverrides(overrides, origin, &config); !s) return s;
  return config;
}

}  // namespace omnimapper::runner
