// EurocReader ("euroc") on small fixtures written by the test: IMU samples,
// ground truth (gt0 and state_groundtruth_estimate0), sensor.yaml, the path
// as <seq> or <seq>/mav0, bad rows under each error policy, saturation, and
// creation through the registry.
#include "omnimapper/plugins/euroc_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/trajectory_file.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const char* kImuHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
    "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
const char* kImuRows =
    "1403715523912140000,-0.0006981317,0.0195476876,0.0767944871,9.218251,0.3023717083,-3.15\n"
    "1403715523917140000,0.001,0.02,0.07,9.3,0.29,-3.25\n"
    "\n"
    "1403715523922140000,0.002,0.03,0.06,9.2,0.28,-3.17\n";
const char* kGtHeader =
    "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
    "q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], "
    "b_w_RS_S_y [rad s^-1], b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], "
    "b_a_RS_S_z [m s^-2]\n";
const char* kGtRows =
    "1403715523912140000,0.5,2.0,0.9,1.0,0.0,0.0,0.0,0.1,0.2,0.3,-0.002,0.02,0.07,-0.01,0.1,0.09\n"
    "1403715523937140000,0.6,2.1,1.0,0.0,1.0,0.0,0.0,0.2,0.3,0.4,-0.003,0.03,0.08,-0.02,0.2,0.19\n";
const char* kYaml =
    "%YAML:1.0\n"
    "sensor_type: imu\n"
    "T_BS:\n"
    "  cols: 4\n"
    "  rows: 4\n"
    "  data: [0.0, -1.0, 0.0, 0.1,\n"
    "         1.0, 0.0, 0.0, 0.2,\n"
    "         0.0, 0.0, 1.0, 0.3,\n"
    "         0.0, 0.0, 0.0, 1.0]\n"
    "rate_hz: 200\n"
    "gyroscope_noise_density: 1.6968e-04     # [ rad / s / sqrt(Hz) ]\n"
    "gyroscope_random_walk: 1.9393e-05\n"
    "accelerometer_noise_density: 2.0000e-3\n"
    "accelerometer_random_walk: 3.0000e-3\n";

void writeFile(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

/// A sequence folder with mav0/imu0/data.csv and, optionally, the other files.
fs::path makeSequence(const std::string& name, const std::string& imu_rows,
                      const std::string& gt_folder = "gt0", const std::string& gt_rows = kGtRows,
                      bool yaml = false) {
  const fs::path dir = testing::scratchDir("euroc_" + name);
  writeFile(dir / "mav0/imu0/data.csv", kImuHeader + imu_rows);
  if (!gt_folder.empty()) writeFile(dir / "mav0" / gt_folder / "data.csv", kGtHeader + gt_rows);
  if (yaml) writeFile(dir / "mav0/imu0/sensor.yaml", kYaml);
  return dir;
}

std::string openError(const EurocOptions& o) {
  auto r = EurocReader::open(o);
  return r.ok() ? std::string("(opened)") : r.error();
}

TEST(EurocReaderTest, ReadsSamplesGroundTruthAndCalibration) {
  EurocOptions o;
  o.folder = makeSequence("basic", kImuRows, "gt0", kGtRows, true);
  auto r = EurocReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EurocReader& reader = **r;
  EXPECT_EQ(reader.sensors(), std::vector<std::string>{"imu"});
  EXPECT_EQ(reader.numElements(), 3u);
  EXPECT_EQ(reader.timeSpan().start.nanoseconds(), 1403715523912140000);
  EXPECT_EQ(reader.timeSpan().end.nanoseconds(), 1403715523922140000);
  EXPECT_DOUBLE_EQ(reader.stats().max_gap_s, 0.005);

  const auto elements = testing::drain(reader);
  ASSERT_EQ(elements.size(), 3u);
  EXPECT_EQ(elements[1].stamp.nanoseconds(), 1403715523917140000);
  EXPECT_EQ(elements[1].sensor, "imu");
  EXPECT_EQ(elements[2].location.line, 5u);  // header, two rows, a blank line
  const auto* imu = dynamic_cast<const core::ImuSample*>(elements[0].raw.get());
  ASSERT_NE(imu, nullptr);
  ASSERT_TRUE(imu->angular_velocity && imu->linear_acceleration);
  EXPECT_DOUBLE_EQ(imu->angular_velocity->y(), 0.0195476876);
  EXPECT_DOUBLE_EQ(imu->linear_acceleration->x(), 9.218251);
  EXPECT_FALSE(imu->orientation_xyzw.has_value());

  // Ground truth: 17 columns, q as w x y z.
  ASSERT_EQ(reader.groundTruthStates().size(), 2u);
  const EurocGroundTruthState& g = reader.groundTruthStates()[1];
  EXPECT_TRUE(g.T_world_body.isApprox(
      core::Pose3(Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0), Eigen::Vector3d(0.6, 2.1, 1.0))));
  EXPECT_EQ(g.velocity, Eigen::Vector3d(0.2, 0.3, 0.4));
  EXPECT_EQ(g.bias.gyro, Eigen::Vector3d(-0.003, 0.03, 0.08));
  EXPECT_EQ(g.bias.accel, Eigen::Vector3d(-0.02, 0.2, 0.19));
  ASSERT_TRUE(reader.groundTruthPath());
  EXPECT_EQ(reader.groundTruthPath()->filename(), "data.csv");
  auto traj = io::readTrajectory(*reader.groundTruthPath());
  ASSERT_TRUE(traj.ok()) << traj.error();
  ASSERT_EQ(traj->size(), 2u);

  const auto near = reader.nearestGroundTruth(core::Timestamp(1403715523930140000), 0.01);
  ASSERT_TRUE(near);
  EXPECT_EQ(near->stamp.nanoseconds(), 1403715523937140000);
  EXPECT_FALSE(reader.nearestGroundTruth(core::Timestamp(1403715523930140000), 0.005));
  EXPECT_FALSE(reader.nearestGroundTruth(core::Timestamp(1403715533912140000), 1.0));

  // sensor.yaml: T_BS (a 90-degree yaw and a lever arm) and the noise densities.
  ASSERT_TRUE(reader.imuCalibration());
  const EurocImuCalibration& c = *reader.imuCalibration();
  EXPECT_TRUE(c.T_body_imu.isApprox(
      core::Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ())),
                  Eigen::Vector3d(0.1, 0.2, 0.3))));
  EXPECT_DOUBLE_EQ(c.rate_hz, 200.0);
  EXPECT_DOUBLE_EQ(c.gyro_noise_density, 1.6968e-4);
  EXPECT_DOUBLE_EQ(c.gyro_random_walk, 1.9393e-5);
  EXPECT_DOUBLE_EQ(c.accel_noise_density, 2.0e-3);
  EXPECT_DOUBLE_EQ(c.accel_random_walk, 3.0e-3);
  ASSERT_EQ(reader.sensorExtrinsics().count("imu"), 1u);

  // Lazy mode and load() give the same sample back.
  EurocOptions same = o;
  same.folder = o.folder / "mav0";  // the mav0 folder works as the path too
  auto lazy = EurocReader::open(same);
  ASSERT_TRUE(lazy.ok()) << lazy.error();
  core::ReaderOptions ro;
  ro.load_raw = false;
  ASSERT_TRUE((*lazy)->setOptions(ro).ok());
  auto e = (*lazy)->next("imu");
  ASSERT_TRUE(e.ok() && e->has_value());
  EXPECT_FALSE((*e)->hasRaw());
  ASSERT_TRUE((*lazy)->load(**e).ok());
  const auto* loaded = dynamic_cast<const core::ImuSample*>((*e)->raw.get());
  ASSERT_NE(loaded, nullptr);
  EXPECT_EQ(*loaded->angular_velocity, *imu->angular_velocity);
  EXPECT_FALSE((*lazy)->next("cam0").ok());
}

TEST(EurocReaderTest, PrefersStateGroundTruthEstimate) {
  EurocOptions o;
  o.folder = makeSequence("gt_pref", kImuRows, "state_groundtruth_estimate0");
  writeFile(o.folder / "mav0/gt0/data.csv", std::string(kGtHeader) + "garbage\n");
  auto r = EurocReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ((*r)->groundTruthStates().size(), 2u);
  EXPECT_EQ((*r)->groundTruthPath()->parent_path().filename(), "state_groundtruth_estimate0");

  o.folder = makeSequence("no_gt", kImuRows, "");
  r = EurocReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_TRUE((*r)->groundTruthStates().empty());
  EXPECT_FALSE((*r)->groundTruthPath());
  EXPECT_TRUE((*r)->sensorExtrinsics().empty());
}

TEST(EurocReaderTest, BadImuRowsNameFileAndLine) {
  EurocOptions o;
  o.folder = makeSequence(
      "nan", "1403715523912140000,0,0,0,0,0,9.8\n1403715523917140000,0,nan,0,0,0,9.8\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:3: column 3 'nan' is not a finite number"));
  o.folder = makeSequence("short", "1403715523912140000,0,0,0,0,0\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:2: expected 7 comma-separated values"));
  o.folder = makeSequence("stamp", "1.5e18,0,0,0,0,0,9.8\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:2: timestamp '1.5e18' is not an integer"));
  const std::string unsorted =
      "1403715523917140000,0,0,0,0,0,9.8\n"
      "1403715523912140000,0,0,0,0,0,9.8\n"
      "1403715523922140000,0,0,0,0,0,9.8\n"
      "1403715523922140000,0,0,0,0,0,9.8\n";
  o.folder = makeSequence("unsorted", unsorted);
  EXPECT_THAT(openError(o), HasSubstr("data.csv:3: timestamp"));

  o.error_policy = io::OrderPolicy::kSkip;
  auto skip = EurocReader::open(o);
  ASSERT_TRUE(skip.ok()) << skip.error();
  EXPECT_EQ((*skip)->numElements(), 2u);
  EXPECT_EQ((*skip)->stats().dropped_unsorted, 1u);
  EXPECT_EQ((*skip)->stats().dropped_duplicates, 1u);

  o.error_policy = io::OrderPolicy::kReorder;
  auto reorder = EurocReader::open(o);
  ASSERT_TRUE(reorder.ok()) << reorder.error();
  EXPECT_EQ((*reorder)->numElements(), 3u);
  EXPECT_EQ((*reorder)->timeSpan().start.nanoseconds(), 1403715523912140000);
  EXPECT_GT((*reorder)->stats().reordered, 0u);

  o.folder = makeSequence("nan_skip",
                          "1403715523912140000,0,0,0,0,0,9.8\nx,1,2\n"
                          "1403715525912140000,0,0,0,0,0,9.8\n");
  o.error_policy = io::OrderPolicy::kSkip;
  auto dropped = EurocReader::open(o);
  ASSERT_TRUE(dropped.ok()) << dropped.error();
  EXPECT_EQ((*dropped)->stats().malformed_skipped, 1u);
  EXPECT_DOUBLE_EQ((*dropped)->stats().max_gap_s, 2.0);  // reported, not an error

  o.folder = makeSequence("only_bad", "x\n");
  EXPECT_THAT(openError(o), HasSubstr("no IMU sample"));
}

TEST(EurocReaderTest, SaturationPolicy) {
  EurocOptions o;
  o.folder = makeSequence("sat",
                          "1403715523912140000,0,0,0,0,0,9.8\n1403715523917140000,0,0,6,0,0,9.8\n"
                          "1403715523922140000,0,0,0,0,0,180\n");
  EXPECT_EQ(openError(o), "(opened)");  // off by default
  o.gyro_saturation = 5.24;
  EXPECT_THAT(openError(o), HasSubstr("data.csv:3: angular velocity reaches gyro_saturation"));
  o.gyro_saturation = 0.0;
  o.accel_saturation = 176.0;
  EXPECT_THAT(openError(o), HasSubstr("data.csv:4: acceleration reaches accel_saturation"));
  o.gyro_saturation = 5.24;
  o.error_policy = io::OrderPolicy::kSkip;
  auto r = EurocReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_EQ((*r)->numElements(), 1u);
  EXPECT_EQ((*r)->stats().saturated_skipped, 2u);
  o.accel_saturation = -1.0;
  EXPECT_THAT(openError(o), HasSubstr("accel_saturation must be >= 0"));
}

TEST(EurocReaderTest, BadGroundTruthAndLayout) {
  EurocOptions o;
  o.folder = makeSequence("gt_quat", kImuRows, "gt0",
                          "1403715523912140000,0,0,0,2.0,0,0,0,0,0,0,0,0,0,0,0,0\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:2: quaternion (w, x, y, z) has norm 2"));
  o.folder = makeSequence("gt_cols", kImuRows, "gt0", "1403715523912140000,0,0,0,1,0,0,0\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:2: expected 17 comma-separated values"));
  o.folder = makeSequence("gt_order", kImuRows, "gt0",
                          "1403715523912140000,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n"
                          "1403715523912140000,0,0,0,1,0,0,0,0,0,0,0,0,0,0,0,0\n");
  EXPECT_THAT(openError(o), HasSubstr("data.csv:3: timestamp"));
  o.folder = testing::scratchDir("euroc_empty_dir");
  EXPECT_THAT(openError(o), HasSubstr("no mav0/imu0/data.csv"));
  o.folder = makeSequence("bad_yaml", kImuRows);
  writeFile(o.folder / "mav0/imu0/sensor.yaml", "T_BS:\n  data: [1, 0, 0]\n");
  EXPECT_THAT(openError(o), HasSubstr("sensor.yaml: T_BS must be a 4x4 matrix"));
  o.folder.clear();
  EXPECT_THAT(openError(o), HasSubstr("no sequence folder"));
}

TEST(EurocReaderTest, CreatedThroughTheRegistry) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerEurocReader(registry).ok());
  EXPECT_FALSE(registerEurocReader(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", makeSequence("registry", kImuRows).string());
  p.set("gyro_saturation", 5.24);
  auto made = registry.createDatasetReader("euroc", "dataset", p);
  ASSERT_TRUE(made.ok()) << made.error();
  EXPECT_EQ(testing::drain(**made).size(), 3u);
  core::ParameterMap typo("dataset.params");
  typo.set("path", "x");
  typo.set("gyro_saturaton", 5.0, 4);
  EXPECT_THAT(registry.createDatasetReader("euroc", "dataset", typo).error(),
              HasSubstr("gyro_saturaton"));
}

}  // namespace
}  // namespace omnimapper::plugins
