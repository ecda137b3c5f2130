// `omnimapper simulate`: synthetic worlds and sensors written in the formats
// of the real datasets, with exact ground truth (docs/simulator.md).
// Flags override the --config file, which overrides the defaults.
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "commands.h"
#include "omnimapper/sim/simulator.h"

namespace omnimapper::apps {

namespace {

struct SimulateArgs {
  std::string world;
  std::string sensors;
  std::optional<std::uint64_t> seed;
  std::optional<double> duration;
  std::optional<double> noise_scale;
  std::string config;
  std::string output;
  bool list_params = false;
};

int runSimulate(const SimulateArgs& a) {
  if (a.list_params) {
    std::cout << sim::paramTableMarkdown();
    return 0;
  }
  if (a.output.empty()) {
    std::cerr << "omnimapper simulate: error: -o DIR is required\n";
    return 2;
  }
  sim::SimConfig config;
  if (!a.config.empty()) {
    if (core::Status s = sim::loadSimConfig(a.config, &config); !s.ok()) {
      std::cerr << "omnimapper simulate: error: " << s.message() << "\n";
      return 2;
    }
  }
  if (!a.world.empty()) {
    config.world = a.world;
  }
  if (!a.sensors.empty()) {
    config.sensors.clear();
    std::stringstream ss(a.sensors);
    std::string item;
    while (std::getline(ss, item, ',')) {
      if (!item.empty()) {
        config.sensors.push_back(item);
      }
    }
  }
  if (a.seed) {
    config.seed = *a.seed;
  }
  if (a.duration) {
    config.trajectory.duration_s = *a.duration;
  }
  if (a.noise_scale) {
    config.noise_scale = *a.noise_scale;
  }
  if (core::Status s = config.validate(); !s.ok()) {
    std::cerr << "omnimapper simulate: error: " << s.message() << "\n";
    return 2;
  }
  const auto start = std::chrono::steady_clock::now();
  const auto result = sim::simulate(config, a.output);
  if (!result.ok()) {
    std::cerr << "omnimapper simulate: error: " << result.error() << "\n";
    return 1;
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::string sensors;
  for (const std::string& s : config.sensors) {
    sensors += (sensors.empty() ? "" : ",") + s;
  }
  char head[256];
  std::snprintf(
      head, sizeof(head),
      "simulated world '%s', sensors %s, seed %llu, noise scale %g: %.1f s, %.1f m driven",
      config.world.c_str(), sensors.c_str(), static_cast<unsigned long long>(config.seed),
      config.noise_scale, result->duration_s, result->distance_m);
  std::cout << head << "\n";
  for (const std::string& line : result->lines) {
    std::cout << "  " << a.output << "/" << line << "\n";
  }
  std::printf("done in %.1f s\n", wall);
  return 0;
}

}  // namespace

void registerSimulateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate",
                                     "Write synthetic sensor data in real dataset formats (CARMEN, "
                                     "KAIST, PCD, TUM RGB-D) with ground truth");
  cmd->add_option("--world", args->world, "office | corridor | campus (default office)");
  cmd->add_option(
      "--sensors", args->sensors,
      "comma-separated: laser2d,odometry,lidar3d,imu,gps,rgbd (default laser2d,odometry)");
  cmd->add_option("--seed", args->seed, "random seed of the sensor noise (default 1)");
  cmd->add_option("--duration", args->duration,
                  "seconds to drive, looping as needed (default: one loop)")
      ->check(CLI::Range(0.0, 86400.0));
  cmd->add_option("--noise-scale", args->noise_scale,
                  "multiplies every noise and bias (0 = exact data; default 1)")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--config", args->config, "YAML file of simulator parameters (docs/simulator.md)")
      ->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "output folder");
  cmd->add_flag("--list-params", args->list_params,
                "print every parameter with its default and exit");
  cmd->callback([args, exit_code]() {
    try {
      *exit_code = runSimulate(*args);
    } catch (const std::exception& e) {
      std::cerr << "omnimapper simulate: error: " << e.what() << "\n";
      *exit_code = 1;
    }
  });
}

}  // namespace omnimapper::apps
