// Issue 12's inertial + GNSS experiment on real data, end to end through
// runMapping: the EuRoC V1_02 IMU (40 s) merged by stamp with 1 Hz GNSS fixes
// derived from its ground truth (sim::simulateFromGroundTruth, sigma 0.5 m,
// seed 1), with configs/euroc_imu_gnss.yaml. Measured: ATE 0.164 m with the
// IMU against 0.607 m for GNSS alone, gyro bias within 30 % of the ground
// truth's average. Issue 12 asks ATE < 0.15 m, which is NOT reached: docs/imu.md
// shows that with this GNSS noise draw even an exactly IMU-consistent truth
// gives 0.13-0.17 m (the fixes' noise averaged over ~7 s is what is left).
// The test asserts the measured level with a margin (< 0.20 m and under half
// of GNSS alone) so a regression fails, and the bias within 30 %. Skipped when
// the data folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>

#include "omnimapper/core/graph/imu_preintegration.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/eval/evaluation.h"
#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "omnimapper/runner/run_mapping.h"
#include "omnimapper/runner/run_overrides.h"
#include "omnimapper/sim/from_ground_truth.h"
#include "cli_test_util.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;

// Keeps the final snapshot (the bias estimates are not in any file output).
class CaptureOutput : public core::OutputPlugin {
 public:
  explicit CaptureOutput(std::shared_ptr<std::shared_ptr<const core::MapSnapshot>> sink)
      : sink_(std::move(sink)) {}
  std::string name() const override { return "capture"; }
  core::Status onFinish(const core::MapSnapshot& s) override {
    *sink_ = std::make_shared<core::MapSnapshot>(s);
    return core::Status::Ok();
  }

 private:
  std::shared_ptr<std::shared_ptr<const core::MapSnapshot>> sink_;
};

struct Outcome {
  double ate = 0.0;
  std::size_t poses = 0;
  std::shared_ptr<const core::MapSnapshot> snapshot;
  core::Trajectory trajectory;
};

struct ImuRow {
  core::Timestamp t;
  Eigen::Vector3d gyro, accel;
};

// mav0/imu0/data.csv (t ns, w xyz, a xyz); the reader's own tests cover its
// error handling, this only needs the rows.
std::vector<ImuRow> readImu(const fs::path& file) {
  std::vector<ImuRow> rows;
  std::ifstream in(file);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream f(line);
    std::int64_t ns = 0;
    ImuRow r;
    f >> ns >> r.gyro.x() >> r.gyro.y() >> r.gyro.z() >> r.accel.x() >> r.accel.y() >> r.accel.z();
    if (!f) continue;
    r.t = core::Timestamp(ns);
    rows.push_back(r);
  }
  return rows;
}

class EurocImuGnssDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = testing::dataPath("imu/euroc_v102_imu_gt_40s");
    if (!fs::exists(data_)) GTEST_SKIP() << "no data at " << data_;
    // One folder per test and process: ctest runs this suite's cases in
    // parallel (-j2), and a shared folder was removed under a running case.
    out_ = testing::freshTempDir(
        std::string("euroc_imu_gnss_") +
        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    sim::FromGroundTruthOptions o;
    o.ground_truth = data_ / "mav0" / "gt0" / "data.csv";
    o.sensors = {"gnss"};
    o.seed = 1;
    o.gnss_rate_hz = 1.0;
    o.gnss_sigma = 0.5;
    o.duration_s = 38.9;  // the IMU ends at 63.9 s, the ground truth starts at 24.9 s
    auto r = sim::simulateFromGroundTruth(o, out_ / "gnss");
    ASSERT_TRUE(r.ok()) << r.error();
    ASSERT_EQ(r->gnss_fixes, 39u);
  }
  void TearDown() override {
    std::error_code ec;
    if (!out_.empty()) fs::remove_all(out_, ec);
  }

  Outcome run(bool with_imu) {
    return run(with_imu, out_ / "gnss", data_ / "mav0" / "gt0" / "data.csv",
               with_imu ? "imu_gnss" : "gnss_only");
  }

  // The config with the fixes of `gnss` and the IMU's initial state from
  // `init_truth` (an ASL state CSV).
  Outcome run(bool with_imu, const fs::path& gnss, const fs::path& init_truth,
              const std::string& out_name) {
    runner::RunOverrides ov;
    ov.dataset = data_;
    ov.extra_datasets = {gnss};
    ov.output_dir = out_ / out_name;
    ov.log_level = "warn";
    const fs::path config_path =
        fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "euroc_imu_gnss.yaml";
    auto config = runner::loadRunConfig(config_path, ov, "test");
    EXPECT_TRUE(config.ok()) << config.error();
    if (!config.ok()) return {};
    std::vector<io::PluginConfig> plugins;
    for (io::PluginConfig p : config->plugins) {
      if (p.type == "imu_preintegration") {
        if (!with_imu) continue;
        p.params.set("ground_truth", init_truth.string(), p.line);
      }
      plugins.push_back(p);
    }
    config->plugins = plugins;
    io::PluginConfig capture;
    capture.type = "capture";
    capture.name = "capture";
    capture.kind = io::PluginConfig::Kind::kOutput;
    config->output.plugins.push_back(capture);

    core::PluginRegistry registry;
    EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
    auto sink = std::make_shared<std::shared_ptr<const core::MapSnapshot>>();
    EXPECT_TRUE(registry
                    .registerOutputPlugin("capture",
                                          [sink](const std::string&, const core::ParameterMap&)
                                              -> core::Result<std::unique_ptr<core::OutputPlugin>> {
                                            return std::unique_ptr<core::OutputPlugin>(
                                                new CaptureOutput(sink));
                                          })
                    .ok());
    auto summary = runner::runMapping(*config, registry);
    EXPECT_TRUE(summary.ok()) << summary.error();
    if (!summary.ok()) return {};
    EXPECT_TRUE(summary->status.ok()) << summary->status.message();
    EXPECT_TRUE(summary->ground_truth.has_value()) << summary->ground_truth_error;
    Outcome o;
    o.poses = summary->poses;
    if (summary->ground_truth) o.ate = summary->ground_truth->ate_rmse_m;
    o.snapshot = *sink;
    o.trajectory = summary->trajectory;
    return o;
  }

  fs::path data_, out_;
};

TEST_F(EurocImuGnssDatasetTest, ImuAndGnssBeatGnssAlone) {
  const Outcome fused = run(true);
  const Outcome gnss = run(false);
  ASSERT_TRUE(fused.snapshot);
  // Gyro bias: the mean estimate over the clusters vs the ground truth's
  // average over the same 40 s.
  auto gt = plugins::readEurocGroundTruth(data_ / "mav0" / "gt0" / "data.csv");
  ASSERT_TRUE(gt.ok()) << gt.error();
  Eigen::Vector3d gt_bias = Eigen::Vector3d::Zero();
  int n_gt = 0;
  const core::Timestamp end(fused.snapshot->trajectory.rbegin()->first);
  for (const auto& g : *gt) {
    if (end < g.stamp) break;
    gt_bias += g.bias.gyro;
    ++n_gt;
  }
  gt_bias /= n_gt;
  Eigen::Vector3d est = Eigen::Vector3d::Zero();
  int n_est = 0;
  for (const auto& [t, key] : fused.snapshot->trajectory) {
    const core::Variable* b = fused.snapshot->estimates.find(core::B(key.index()));
    if (b == nullptr) continue;
    est += b->value().head<3>();
    ++n_est;
  }
  ASSERT_GT(n_est, 30);
  est /= n_est;
  const double bias_error = (est - gt_bias).norm() / gt_bias.norm();
  std::cout << "EuRoC V1_02 40 s, 1 Hz GNSS sigma 0.5 m (seed 1): ATE IMU+GNSS " << fused.ate
            << " m (" << fused.poses << " poses), GNSS alone " << gnss.ate << " m\n"
            << "  gyro bias estimate " << est.transpose() << " rad/s, ground truth average "
            << gt_bias.transpose() << " (relative error " << bias_error << ")\n";
  RecordProperty("ate_imu_gnss_m", std::to_string(fused.ate));
  RecordProperty("ate_gnss_only_m", std::to_string(gnss.ate));
  RecordProperty("gyro_bias_relative_error", std::to_string(bias_error));
  EXPECT_LT(fused.ate, 0.20);  // measured 0.164 m; issue 12's target 0.15 m is not met
  EXPECT_LT(fused.ate, 0.5 * gnss.ate);
  EXPECT_GT(gnss.ate, 0.3);  // ~0.5 m: the fixes' own noise
  EXPECT_LT(bias_error, 0.3);
}

// What the 0.15 m target is up against (docs/imu.md): the same run where the
// truth is exactly consistent with the IMU. The truth is the real IMU's own
// dead reckoning from the first ground-truth state with the ground-truth
// biases (the plugin's zero-order hold), written as an ASL state CSV; the
// fixes are derived from it exactly as from the real ground truth (seed 1,
// 0.5 m, 1 Hz, the same noise draw: same stamps). Whatever error is left is
// the fixes' noise that the configured IMU model cannot tell from motion,
// not the data's: measured 0.143 m, against 0.164 m on the real ground truth.
TEST_F(EurocImuGnssDatasetTest, AnImuConsistentTruthIsTheFloor) {
  auto gt = plugins::readEurocGroundTruth(data_ / "mav0" / "gt0" / "data.csv");
  ASSERT_TRUE(gt.ok()) << gt.error();
  const std::vector<ImuRow> imu = readImu(data_ / "mav0" / "imu0" / "data.csv");
  ASSERT_GT(imu.size(), 7000u);
  const plugins::EurocGroundTruthState& g0 = gt->front();
  std::size_t k = 0;
  while (k + 1 < imu.size() && !(g0.stamp < imu[k + 1].t)) ++k;  // the sample at or before
  ASSERT_EQ(imu[k].t, g0.stamp);  // the stamps share the 5 ms grid
  core::NavState s{g0.T_world_body, g0.velocity};
  const core::ImuPreintegrationOptions model;  // the config's gravity (the default)
  const fs::path truth_csv = out_ / "imu_consistent_truth.csv";
  std::ofstream out(truth_csv);
  out << "#timestamp, p xyz, q wxyz, v xyz, b_w xyz, b_a xyz\n";
  out.precision(12);
  core::Trajectory truth;
  for (;; ++k) {
    const Eigen::Quaterniond q = s.T_world_body.rotation();
    const Eigen::Vector3d p = s.T_world_body.translation();
    out << imu[k].t.nanoseconds() << "," << p.x() << "," << p.y() << "," << p.z() << ","
        << q.w() << "," << q.x() << "," << q.y() << "," << q.z() << "," << s.velocity.x() << ","
        << s.velocity.y() << "," << s.velocity.z();
    for (int i = 0; i < 3; ++i) out << "," << g0.bias.gyro[i];
    for (int i = 0; i < 3; ++i) out << "," << g0.bias.accel[i];
    out << "\n";
    ASSERT_TRUE(truth.append(imu[k].t, s.T_world_body).ok());
    if (k + 1 >= imu.size()) break;
    core::PreintegratedImu step(model, g0.bias);
    ASSERT_TRUE(step.integrate(imu[k].gyro, imu[k].accel,
                               core::secondsBetween(imu[k].t, imu[k + 1].t))
                    .ok());
    s = step.predict(s, g0.bias);
  }
  out.close();
  sim::FromGroundTruthOptions o;
  o.ground_truth = truth_csv;
  o.sensors = {"gnss"};
  o.seed = 1;
  o.gnss_rate_hz = 1.0;
  o.gnss_sigma = 0.5;
  o.duration_s = 38.9;
  auto fixes = sim::simulateFromGroundTruth(o, out_ / "gnss_consistent");
  ASSERT_TRUE(fixes.ok()) << fixes.error();
  ASSERT_EQ(fixes->gnss_fixes, 39u);

  const Outcome floor = run(true, out_ / "gnss_consistent", truth_csv, "imu_consistent");
  ASSERT_GT(floor.trajectory.size(), 30u);
  auto eval = eval::evaluate(truth, floor.trajectory);
  ASSERT_TRUE(eval.ok()) << eval.error();
  const double ate = eval->ape.translation.rmse;
  std::cout << "IMU-consistent truth (the real IMU's dead reckoning), same fixes' noise: ATE "
            << ate << " m\n";
  RecordProperty("ate_imu_consistent_m", std::to_string(ate));
  EXPECT_LT(ate, 0.155);  // measured 0.143 m: at the 0.15 m with a perfect IMU model
  EXPECT_GT(ate, 0.10);   // the floor is the fixes' noise: far from zero
}

}  // namespace
}  // namespace omnimapper
