// Issue 12, "fixed-lag mode gives flat memory over the whole run", for the
// inertial part of configs/kaist_lidar_imu_gnss_fixed_lag.yaml: the simulated
// KAIST layout (campus loop, xsens IMU 100 Hz, VRS GPS 10 Hz, encoders) over
// 600 s, i.e. 6000 poses and 6.5 laps, through runMapping with the config's
// backend (fixed_lag, lag = window_size = 100) and bounded history.
//
// The lidar entry is dropped: simulating 6000 VLP-16 scans takes minutes, and
// the lidar odometry's memory is the lidar plugin's (docs/benchmarks.md has
// the full pipeline's RSS over the 93 s run). What this test holds:
//   - memory: after a warm-up (the first 10 % of the run) the resident set
//     grows by at most 10 % (measured 136.0 -> 137.4 MiB, +1.1 %);
//   - accuracy: ATE < 0.03 m (measured 0.008 m), so the fixed lag does not
//     buy flat memory with a wrong estimate (window_size 20, the backend's
//     default, gives 0.38 m on the 93 s set: docs/benchmarks.md);
// OMNIMAPPER_SOAK_SECONDS sets the simulated length (default 600 s).
// Label slow.
#include <gtest/gtest.h>
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <vector>

#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/runner/run_overrides.h"
#include "omnimapper/sim/sim_config.h"
#include "omnimapper/sim/simulator.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

std::size_t residentBytes() {
  // Freed heap pages go back to the kernel first, so RSS counts what is still
  // allocated (as tests/mapper/fixed_lag_soak_test.cpp does).
  malloc_trim(0);
  std::ifstream statm("/proc/self/statm");
  std::size_t size_pages = 0, resident_pages = 0;
  statm >> size_pages >> resident_pages;
  return resident_pages * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

double mib(std::size_t bytes) { return static_cast<double>(bytes) / (1024.0 * 1024.0); }

double soakSeconds() {
  const char* env = std::getenv("OMNIMAPPER_SOAK_SECONDS");
  if (env == nullptr || *env == '\0') return 600.0;
  return std::max(100.0, std::strtod(env, nullptr));
}

// Samples the resident set every 20th snapshot and at the end. Snapshots come
// at a steady rate over the run (one per commit), so the first 10 % of the
// samples are the first 10 % of the run. (The snapshot's trajectory is only
// the live window with bounded history, so it cannot count the poses.)
class RssProbe : public core::OutputPlugin {
 public:
  explicit RssProbe(std::shared_ptr<std::vector<std::size_t>> out) : out_(std::move(out)) {}
  std::string name() const override { return "rss_probe"; }
  core::Status onUpdate(const core::MapSnapshot& /*snapshot*/) override {
    if (++calls_ % 20 == 0) out_->push_back(residentBytes());
    return core::Status::Ok();
  }
  core::Status onFinish(const core::MapSnapshot& /*snapshot*/) override {
    out_->push_back(residentBytes());
    return core::Status::Ok();
  }

 private:
  std::shared_ptr<std::vector<std::size_t>> out_;
  std::size_t calls_ = 0;
};

TEST(KaistImuFixedLagSoakTest, MemoryStaysFlatAndTheEstimateRight) {
  const double seconds = soakSeconds();
  const fs::path dir = fs::temp_directory_path() / "omnimapper_kaist_imu_fixed_lag_soak";
  fs::remove_all(dir);
  sim::SimConfig sc;
  sc.world = "campus";
  sc.sensors = {"imu", "gps", "odometry"};
  sc.seed = 1;
  sc.trajectory.duration_s = seconds;
  auto simulated = sim::simulate(sc, dir / "sim");
  ASSERT_TRUE(simulated.ok()) << simulated.error();

  runner::RunOverrides ov;
  ov.dataset = dir / "sim" / "kaist";
  ov.output_dir = dir / "out";
  ov.log_level = "warn";
  auto config = runner::loadRunConfig(
      fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "kaist_lidar_imu_gnss_fixed_lag.yaml", ov,
      "test");
  ASSERT_TRUE(config.ok()) << config.error();
  ASSERT_EQ(config->backend.mode, core::BackendMode::kFixedLag);
  ASSERT_EQ(config->backend.window_size, config->backend.lag);
  std::vector<io::PluginConfig> plugins;
  for (const io::PluginConfig& p : config->plugins) {
    if (p.type != "lidar_odometry") plugins.push_back(p);
  }
  ASSERT_EQ(plugins.size(), config->plugins.size() - 1);
  config->plugins = plugins;
  config->dataset.params.set("sensors", std::string("imu,vrs_gps,encoder"));

  auto samples = std::make_shared<std::vector<std::size_t>>();
  io::PluginConfig probe;
  probe.type = "rss_probe";
  probe.name = "rss_probe";
  probe.kind = io::PluginConfig::Kind::kOutput;
  config->output.plugins.push_back(probe);
  core::PluginRegistry registry;
  ASSERT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  ASSERT_TRUE(registry
                  .registerOutputPlugin(
                      "rss_probe",
                      [samples](const std::string&, const core::ParameterMap&)
                          -> core::Result<std::unique_ptr<core::OutputPlugin>> {
                        return std::unique_ptr<core::OutputPlugin>(new RssProbe(samples));
                      })
                  .ok());

  auto summary = runner::runMapping(*config, registry);
  ASSERT_TRUE(summary.ok()) << summary.error();
  ASSERT_TRUE(summary->status.ok()) << summary->status.message();
  ASSERT_TRUE(summary->ground_truth.has_value()) << summary->ground_truth_error;
  const std::size_t poses = summary->poses;
  EXPECT_GT(poses, static_cast<std::size_t>(9.0 * seconds));  // the 10 Hz VRS fixes

  // RSS after the warm-up (the first 10 % of the samples) and the largest
  // after it, including the end (the final solve and outputs).
  ASSERT_GE(samples->size(), 20u);
  const std::size_t warm = (*samples)[samples->size() / 10];
  const std::size_t most =
      *std::max_element(samples->begin() + static_cast<long>(samples->size() / 10), samples->end());
  const double growth = static_cast<double>(most) / static_cast<double>(warm) - 1.0;
  const double ate = summary->ground_truth->ate_rmse_m;
  std::cout << "simulated KAIST, " << seconds << " s, " << poses
            << " poses, fixed lag (IMU + VRS GPS + encoders): RSS after warm-up " << mib(warm)
            << " MiB, largest " << mib(most) << " MiB (" << 100.0 * growth << " %), ATE " << ate
            << " m\n";
  RecordProperty("rss_warm_mib", std::to_string(mib(warm)));
  RecordProperty("rss_max_mib", std::to_string(mib(most)));
  RecordProperty("ate_m", std::to_string(ate));
  EXPECT_LT(growth, 0.10);
  EXPECT_LT(ate, 0.03);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace omnimapper
