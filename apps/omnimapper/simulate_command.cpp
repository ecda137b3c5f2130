// `omnimapper simulate`: synthetic worlds and sensors written in the formats
// of the real datasets, with exact ground truth (docs/simulator.md).
// Flags override the --config file, which overrides the defaults.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_common.h"
#include "commands.h"
#include "tool_commands.h"
#include "omnimapper/sim/from_ground_truth.h"
#include "omnimapper/sim/simulator.h"

namespace omnimapper::apps {

namespace {

struct SimulateArgs {
  sim::SimOverrides overrides;
  std::string sensors;         ///< --sensors as typed
  bool sensors_given = false;  ///< --sensors "" is an error, not "the defaults"
  std::string config;
  std::string output;
  bool list_params = false;
  std::string from_ground_truth;  ///< --from-ground-truth FILE
  double gnss_rate_hz = 1.0;
  double gnss_sigma = 0.5;
};

int usageError(const std::string& message) {
  std::cerr << "omnimapper simulate: error: " << message << "\n";
  return 2;
}

// --from-ground-truth: gnss / odometry from a real ground truth, as csv_log.
int runFromGroundTruth(const SimulateArgs& a) {
  sim::FromGroundTruthOptions o;
  o.ground_truth = a.from_ground_truth;
  std::string item;
  for (char c : (a.sensors_given ? a.sensors : std::string("gnss")) + ",") {
    if (c == ',') {
      if (!item.empty()) o.sensors.push_back(item);
      item.clear();
    } else if (c != ' ') {
      item += c;
    }
  }
  if (a.overrides.seed) o.seed = *a.overrides.seed;
  if (a.overrides.duration_s) o.duration_s = *a.overrides.duration_s;
  o.gnss_rate_hz = a.gnss_rate_hz;
  o.gnss_sigma = a.gnss_sigma;
  const auto result = sim::simulateFromGroundTruth(o, a.output);
  if (!result.ok()) {
    std::cerr << "omnimapper simulate: error: " << result.error() << "\n";
    return 1;
  }
  std::cout << "from ground truth " << a.from_ground_truth << " (" << result->ground_truth_poses
            << " poses, " << result->duration_s << " s), seed " << o.seed << ":\n";
  for (const std::string& line : result->lines) {
    std::cout << "  " << a.output << "/" << line << "\n";
  }
  return 0;
}

int runSimulate(const SimulateArgs& a) {
  if (a.list_params) {
    std::cout << sim::paramTableMarkdown();
    return 0;
  }
  if (a.output.empty()) return usageError("-o DIR is required");
  if (!a.from_ground_truth.empty()) return runFromGroundTruth(a);
  sim::SimConfig config;
  if (!a.config.empty()) {
    if (core::Status s = sim::loadSimConfig(a.config, &config); !s.ok()) {
      return usageError(s.message());
    }
  }
  sim::SimOverrides overrides = a.overrides;
  if (a.sensors_given) overrides.sensors = a.sensors;
  if (core::Status s = sim::applyOverrides(overrides, &config); !s.ok()) {
    return usageError(s.message());
  }
  const auto start = std::chrono::steady_clock::now();
  const auto result = sim::simulate(config, a.output);
  if (!result.ok()) {
    std::cerr << "omnimapper simulate: error: " << result.error() << "\n";
    return 1;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << sim::formatSimReport(config, *result, a.output);
  std::printf("done in %.1f s\n", wall);
  return 0;
}

}  // namespace

void registerSimulateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<SimulateArgs>();
  sim::SimOverrides& o = args->overrides;
  CLI::App* cmd = app.add_subcommand("simulate", toolCommandDescription("simulate"));
  cmd->add_option("--world", o.world, "office | corridor | campus (default office)");
  CLI::Option* sensors = cmd->add_option(
      "--sensors", args->sensors,
      "comma-separated: laser2d,odometry,lidar3d,imu,gps,rgbd (default laser2d,odometry)");
  cmd->add_option("--seed", o.seed, "random seed of the sensor noise (default 1)");
  cmd->add_option("--duration", o.duration_s,
                  "seconds to drive, looping as needed (default: one loop)")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--noise-scale", o.noise_scale,
                  "multiplies every noise and bias (0 = exact data; default 1)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--max-output-mb", o.max_output_mb,
                  "refuse to start when the estimated output exceeds this many MiB (default "
                  "1024)")
      ->check(CLI::Range(1.0, 1e7));
  cmd->add_option("--config", args->config, "YAML file of simulator parameters (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "output folder");
  cmd->add_option("--from-ground-truth", args->from_ground_truth,
                  "derive --sensors gnss,odometry from this ground truth (tum, euroc, ...) and "
                  "write them as csv_log at its stamps (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--gnss-rate", args->gnss_rate_hz,
                  "with --from-ground-truth: GNSS fixes per second (default 1)")
      ->check(CLI::Range(1e-6, 1000.0));
  cmd->add_option("--gnss-sigma", args->gnss_sigma,
                  "with --from-ground-truth: GNSS noise per axis, m (default 0.5)")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_flag("--list-params", args->list_params,
                "print every parameter with its default and exit");
  setGuardedCallback(cmd, exit_code, [args, sensors] {
    args->sensors_given = sensors->count() > 0;
    return runSimulate(*args);
  });
}

}  // namespace omnimapper::apps
