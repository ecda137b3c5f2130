// Preintegration on real data: EuRoC V1_02 (ADIS16448 at 200 Hz, 40 s) from
// ../shared/data/imu/euroc_v102_imu_gt_40s read with the "euroc" reader.
// Over 0.5 s windows starting at ground-truth states, the IMU is preintegrated
// at the ground-truth bias and the state at the window end predicted from the
// ground-truth state at its start; the prediction is compared with the ground
// truth there. With the biases set to zero the error must be clearly larger.
// Also: the ImuFactor's chi2 at the ground-truth states, per factor, with the
// datasheet noise (printed) and with the noise configs/euroc_imu_gnss.yaml
// configures (asserted: mean chi2 within 2x of the dimension 9, over every
// 0.5 s window that starts at a ground-truth row).
// Skipped when the data folder is absent.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <vector>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/imu_factor.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/io/config.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "omnimapper/plugins/imu_preintegration_plugin.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

struct Sample {
  core::Timestamp stamp;
  Eigen::Vector3d gyro, accel;
};

struct WindowResult {
  double position_error;       // m
  double rotation_error;       // deg
  double velocity_error;       // m/s
  double chi2;                 // ImuFactor at the ground-truth states and bias
  Eigen::Vector3d block_chi2;  // rotation, velocity, position blocks alone (marginal covariance)
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

class EurocImuDatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto folder = testing::dataPath("imu/euroc_v102_imu_gt_40s");
    if (!std::filesystem::exists(folder)) GTEST_SKIP() << "no data at " << folder;
    EurocOptions o;
    o.folder = folder;
    auto r = EurocReader::open(o);
    ASSERT_TRUE(r.ok()) << r.error();
    reader_ = std::move(r).value();
    for (const core::Element& e : testing::drain(*reader_)) {
      const auto* imu = dynamic_cast<const core::ImuSample*>(e.raw.get());
      ASSERT_TRUE(imu && imu->angular_velocity && imu->linear_acceleration);
      samples_.push_back({e.stamp, *imu->angular_velocity, *imu->linear_acceleration});
    }
  }

  // Every 0.5 s window [t_i, t_i + 0.5 s] between ground-truth rows inside
  // the IMU span: non-overlapping (`sliding` false) or one from every row.
  std::vector<WindowResult> run(bool zero_bias,
                                const core::ImuPreintegrationOptions& options =
                                    core::ImuPreintegrationOptions(),  // EuRoC datasheet
                                bool sliding = false) const {
    const auto& gt = reader_->groundTruthStates();
    std::vector<WindowResult> out;
    constexpr std::int64_t kWindowNs = 500000000;
    core::Timestamp last_start;
    for (const auto& gi : gt) {
      if (gi.stamp < samples_.front().stamp) continue;
      // Non-overlapping windows on a 0.5 s grid from the first state.
      const auto gj =
          reader_->nearestGroundTruth(core::Timestamp(gi.stamp.nanoseconds() + kWindowNs), 1e-4);
      if (!gj || samples_.back().stamp < gj->stamp) break;
      if (!sliding && !out.empty() && core::nanosecondsBetween(last_start, gi.stamp) < kWindowNs) {
        continue;
      }
      last_start = gi.stamp;
      const core::ImuBias bias = zero_bias ? core::ImuBias() : gi.bias;
      core::PreintegratedImu pim(options, bias);
      for (std::size_t k = 0; k + 1 < samples_.size(); ++k) {
        // The sample at s_k holds until s_k+1; clip to the window.
        const core::Timestamp a = std::max(samples_[k].stamp, gi.stamp);
        const core::Timestamp b = std::min(samples_[k + 1].stamp, gj->stamp);
        if (!(a < b)) continue;
        const core::Status s =
            pim.integrate(samples_[k].gyro, samples_[k].accel, core::secondsBetween(a, b));
        EXPECT_TRUE(s.ok()) << s.message();
      }
      const core::NavState pred = pim.predict({gi.T_world_body, gi.velocity}, bias);
      WindowResult w;
      w.position_error = (pred.T_world_body.translation() - gj->T_world_body.translation()).norm();
      w.rotation_error = core::logQuaternion(pred.T_world_body.rotation().conjugate() *
                                             gj->T_world_body.rotation())
                             .norm() *
                         180.0 / M_PI;
      w.velocity_error = (pred.velocity - gj->velocity).norm();
      auto f =
          core::ImuFactor::create(core::X(0), core::V(0), core::B(0), core::X(1), core::V(1), pim);
      EXPECT_TRUE(f.ok()) << f.error();
      if (!f.ok()) continue;
      const Eigen::VectorXd r =
          (*f)->noiseModel().sqrtInformation() *
          (*f)->error(gi.T_world_body, gi.velocity, bias, gj->T_world_body, gj->velocity);
      w.chi2 = r.squaredNorm();
      const core::Vector9d e =
          (*f)->error(gi.T_world_body, gi.velocity, bias, gj->T_world_body, gj->velocity);
      for (int b = 0; b < 3; ++b) {
        const Eigen::Matrix3d cov = pim.covariance().block<3, 3>(3 * b, 3 * b);
        w.block_chi2[b] = e.segment<3>(3 * b).dot(cov.ldlt().solve(e.segment<3>(3 * b)));
      }
      out.push_back(w);
    }
    return out;
  }

  std::unique_ptr<EurocReader> reader_;
  std::vector<Sample> samples_;
};

TEST_F(EurocImuDatasetTest, PredictionOverHalfSecondWindows) {
  ASSERT_EQ(samples_.size(), 7999u);
  ASSERT_GT(reader_->groundTruthStates().size(), 3000u);
  const auto with_bias = run(false);
  const auto no_bias = run(true);
  ASSERT_GE(with_bias.size(), 70u);  // 39 s of IMU inside the ground truth
  ASSERT_EQ(with_bias.size(), no_bias.size());
  std::vector<double> p, r, v, chi2, p0, r0;
  for (const auto& w : with_bias) {
    p.push_back(w.position_error);
    r.push_back(w.rotation_error);
    v.push_back(w.velocity_error);
    chi2.push_back(w.chi2);
  }
  for (const auto& w : no_bias) {
    p0.push_back(w.position_error);
    r0.push_back(w.rotation_error);
  }
  double mean_chi2 = 0.0;
  Eigen::Vector3d mean_block = Eigen::Vector3d::Zero();
  for (double c : chi2) mean_chi2 += c / static_cast<double>(chi2.size());
  for (const auto& w : with_bias)
    mean_block += w.block_chi2 / static_cast<double>(with_bias.size());
  std::cout << "EuRoC V1_02, " << with_bias.size() << " windows of 0.5 s\n"
            << "  GT bias:   median position error " << median(p) << " m, rotation " << median(r)
            << " deg, velocity " << median(v) << " m/s\n"
            << "  zero bias: median position error " << median(p0) << " m, rotation " << median(r0)
            << " deg\n"
            << "  ImuFactor chi2 at GT: median " << median(chi2) << ", mean " << mean_chi2
            << " (dimension 9); rotation, velocity, position blocks alone: "
            << mean_block.transpose() << " (dimension 3 each)\n";
  RecordProperty("median_position_error_m", std::to_string(median(p)));
  RecordProperty("median_rotation_error_deg", std::to_string(median(r)));
  RecordProperty("median_position_error_zero_bias_m", std::to_string(median(p0)));
  RecordProperty("median_rotation_error_zero_bias_deg", std::to_string(median(r0)));
  RecordProperty("mean_chi2", std::to_string(mean_chi2));

  EXPECT_LT(median(p), 0.05);  // a few cm over 0.5 s
  EXPECT_LT(median(r), 0.2);   // deg
  EXPECT_GT(median(p0), 3.0 * median(p));
  EXPECT_GT(median(r0), 3.0 * median(r));
}

// The noise the EuRoC config gives the imu_preintegration plugin.
core::ImuPreintegrationOptions configuredNoise() {
  const auto path =
      std::filesystem::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "euroc_imu_gnss.yaml";
  auto config = io::loadConfig(path);
  EXPECT_TRUE(config.ok()) << config.error();
  if (config.ok()) {
    for (const io::PluginConfig& p : config->plugins) {
      if (p.type != "imu_preintegration") continue;
      core::ParameterMap params = p.params;
      params.set("sensors", std::string("imu"), p.line);
      auto o = ImuPreintegrationPlugin::optionsFrom(params);
      EXPECT_TRUE(o.ok()) << o.error();
      if (o.ok()) return o->effectiveImu();
    }
  }
  ADD_FAILURE() << "no imu_preintegration plugin in " << path;
  return {};
}

TEST_F(EurocImuDatasetTest, ChiSquareIsConsistentWithTheConfiguredNoise) {
  const core::ImuPreintegrationOptions datasheet;
  const core::ImuPreintegrationOptions configured = configuredNoise();
  // The config must inflate: the datasheet alone is far from consistent.
  ASSERT_GT(configured.gyro_noise_density, datasheet.gyro_noise_density);
  const auto windows = run(false, configured, /*sliding=*/true);
  const auto raw = run(false, datasheet, /*sliding=*/true);
  ASSERT_GT(windows.size(), 1400u);  // every 40 Hz row with 0.5 s of IMU after it
  double mean = 0.0, mean_raw = 0.0;
  Eigen::Vector3d block = Eigen::Vector3d::Zero();
  std::vector<double> chi2;
  for (const auto& w : windows) {
    mean += w.chi2 / static_cast<double>(windows.size());
    block += w.block_chi2 / static_cast<double>(windows.size());
    chi2.push_back(w.chi2);
  }
  for (const auto& w : raw) mean_raw += w.chi2 / static_cast<double>(raw.size());
  std::cout << "EuRoC V1_02, " << windows.size() << " sliding windows of 0.5 s\n"
            << "  datasheet noise: mean chi2 " << mean_raw << "\n"
            << "  configured noise (gyro " << configured.gyro_noise_density << ", accel "
            << configured.accel_noise_density << "): mean chi2 " << mean << ", median "
            << median(chi2) << "; rotation, velocity, position blocks " << block.transpose()
            << "\n";
  RecordProperty("mean_chi2_configured", std::to_string(mean));
  RecordProperty("mean_chi2_datasheet", std::to_string(mean_raw));
  EXPECT_GT(mean_raw, 18.0);  // why the config inflates
  EXPECT_LT(mean, 18.0);      // within 2x of the dimension 9 ...
  EXPECT_GT(mean, 4.5);       // ... both ways: not inflated into meaninglessness
}

}  // namespace
}  // namespace omnimapper::plugins
