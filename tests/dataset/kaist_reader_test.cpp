// plugins::KaistReader ("kaist") on SYNTHETIC sequences written by this test
// (there is no real KAIST data in the project): encoder ticks of a known
// straight line and a known arc integrated exactly, both IMU versions, GPS
// fixes of known ENU offsets, a Velodyne .bin with known points, calibration,
// global_pose.csv through io::readTrajectory, the policies, and each error
// message for malformed input.
#include "omnimapper/plugins/kaist_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>

#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/odometry_plugin.h"
#include "test_data.h"

#include "reader_test_util.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;
using core::Timestamp;
using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kT0 = 1544582648000000000;  // a Unix stamp in ns, as KAIST uses
constexpr int kStraightSteps = 10;
constexpr int kArcSteps = 20;
constexpr double kDiameter = 0.65, kResolution = 4096.0, kWheelBase = 1.5;
const core::Geodetic kOrigin{37.5, 127.0, 20.0};

void write(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

std::string ns(std::int64_t offset_ms) { return std::to_string(kT0 + offset_ms * 1000000); }

std::string geodeticRow(const core::Geodetic& g) {
  return num(g.latitude_deg) + "," + num(g.longitude_deg);
}

// One bin with three known points.
std::string cloudBytes() {
  const float p[3][4] = {{1.0f, 2.0f, 3.0f, 10.0f}, {-4.5f, 0.25f, 1e3f, 0.0f},
                         {0.0f, 0.0f, -1.0f, 255.0f}};
  std::string out(sizeof(p), '\0');
  std::memcpy(out.data(), p, sizeof(p));  // the test host is little-endian like the files
  return out;
}

// The ENU offsets of the GPS fixes (gps.csv) and of the VRS fixes.
const Eigen::Vector3d kGpsEnu[] = {{0, 0, 0}, {10.0, 5.0, 1.0}, {-3.0, 20.0, -0.5}};
const Eigen::Vector3d kVrsEnu[] = {{2.0, 1.0, 0.0}, {4.0, -7.0, 0.2}};

// A tiny synthetic sequence. Encoder at 100 Hz from kT0: 10 straight steps
// (100 ticks each wheel), then 20 arc steps (left 80, right 120 ticks).
fs::path writeSequence(const std::string& name, bool imu_full = true) {
  const fs::path root = testing::scratchDir("kaist_" + name);
  const fs::path data = root / "sensor_data", calib = root / "calibration";
  write(calib / "EncoderParameter.txt",
        "# synthetic encoder calibration\nEncoder resolution: 4096\nEncoder left wheel diameter: "
        "0.65\nEncoder right wheel diameter: 0.65\nEncoder wheel base: 1.5\n");
  write(calib / "Vehicle2LeftVLP.txt",
        "Vehicle2LeftVLP extrinsic (synthetic)\nRPY, R, T\nRPY: 0 0 90\n"
        "R: 0.0000004 -1 0 1 0.0000003 0 0 0 1\nT: 0.8349 -0.0127 1.7642\n");
  write(calib / "Vehicle2IMU.txt", "IMU\nfields\nR: 1 0 0 0 1 0 0 0 1\nT: -0.07 0 1.7\n");

  std::string stamps, encoder;
  long left = 0, right = 0;
  for (int k = 0; k <= kStraightSteps + kArcSteps; ++k) {
    if (k > 0 && k <= kStraightSteps) left += 100, right += 100;
    if (k > kStraightSteps) left += 80, right += 120;
    encoder += ns(10 * k) + "," + std::to_string(left) + "," + std::to_string(right) + "\n";
    stamps += ns(10 * k) + ",encoder\n";
    if (k == 5) stamps += ns(10 * k + 1) + ",imu\n" + ns(10 * k + 2) + ",fog\n";
    if (k == 6) stamps += ns(10 * k + 1) + ",sick_back\n" + ns(10 * k + 3) + ",velodyne_left\n";
    if (k == 7) stamps += ns(10 * k + 1) + ",gps\n" + ns(10 * k + 2) + ",vrs\n";
    if (k == 8) stamps += ns(10 * k + 1) + ",gps\n" + ns(10 * k + 2) + ",vrs\n";
    if (k == 9) stamps += ns(10 * k + 1) + ",gps\n" + ns(10 * k + 4) + ",altimeter\n";
  }
  write(data / "encoder.csv", encoder);
  write(data / "data_stamp.csv", stamps);
  const std::string q = "0,0,0.38268343236508978,0.92387953251128674";  // yaw 45 deg
  write(data / "xsens_imu.csv",
        ns(51) + "," + q + ",0,0,0.78539816339744828" +
            (imu_full ? ",0.01,-0.02,0.3,0.1,0.2,9.81,0.5,0.6,0.7" : "") + "\n");
  write(data / "fog.csv", ns(52) + ",0.0001,-0.0002,0.0003\n");
  write(data / "altimeter.csv", ns(94) + ",31.25\n");
  const core::LocalEnu enu(kOrigin);
  std::string gps;
  for (int i = 0; i < 3; ++i) {
    const core::Geodetic g = enu.toGeodetic(kGpsEnu[i]);
    gps += ns(71 + 10 * i) + "," + geodeticRow(g) + "," + num(g.altitude_m) +
           ",0.25,0,0,0,0.36,0,0,0,1\n";
  }
  write(data / "gps.csv", gps);
  std::string vrs;
  for (int i = 0; i < 2; ++i) {
    const core::Geodetic g = enu.toGeodetic(kVrsEnu[i]);
    vrs += ns(72 + 10 * i) + "," + geodeticRow(g) + ",332997.1,4140823.2," + num(g.altitude_m) +
           (i == 0 ? ",4" : ",1") + ",12,0.8,0.02,0.03,0.05,1,0,0,0,A\n";
  }
  write(data / "vrs_gps.csv", vrs);
  write(data / "VLP_left_stamp.csv", ns(63) + "\n");
  write(data / "VLP_left" / (ns(63) + ".bin"), cloudBytes());
  write(root / "global_pose.csv",
        ns(0) + ",1,0,0,332997.123456789,0,1,0,4140823.987654321,0,0,1,19.5\n" + ns(10) +
            ",0,-1,0,332998.5,1,0,0,4140824.25,0,0,1,19.75\n");
  return root;
}

KaistOptions optionsFor(const fs::path& root, io::OrderPolicy policy = io::OrderPolicy::kFail) {
  KaistOptions o;
  o.folder = root;
  o.error_policy = policy;
  return o;
}

constexpr auto openOk = omnimapper::testing::openReader<KaistReader, KaistOptions>;
constexpr auto openError = omnimapper::testing::openReaderError<KaistReader, KaistOptions>;

using omnimapper::testing::drain;

std::vector<core::Element> ofSensor(const std::vector<core::Element>& all, const std::string& s) {
  std::vector<core::Element> out;
  for (const auto& e : all) {
    if (e.sensor == s) out.push_back(e);
  }
  return out;
}

double value(const core::Element& e, const std::string& column) {
  auto rec = e.rawAs<io::NumericRecord>();
  EXPECT_TRUE(rec) << e.sensor;
  if (!rec) return NAN;
  auto v = rec->get(column);
  EXPECT_TRUE(v.has_value()) << column;
  return v.value_or(NAN);
}

TEST(KaistReaderTest, MergesEventsInDataStampOrder) {
  auto r = openOk(optionsFor(writeSequence("order")));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"encoder", "imu", "fog", "altimeter", "gps",
                                                    "vrs_gps", "velodyne_left"}));
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 31u + 1 + 1 + 1 + 3 + 2 + 1 + 0);  // sick_back is ignored
  EXPECT_EQ(r->extent()->elements, all.size());
  EXPECT_EQ(r->stats().ignored_events, 1u);
  EXPECT_EQ(r->stats().unlisted_rows, 0u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, i);
    if (i > 0) {
      EXPECT_LE(all[i - 1].stamp, all[i].stamp);
    }
  }
  EXPECT_EQ(all.front().stamp, Timestamp(kT0));
  EXPECT_EQ(r->extent()->span.end, Timestamp(kT0 + 300000000));
  // next(sensor) has its own cursor and the same ids.
  auto r2 = openOk(optionsFor(writeSequence("order2")));
  auto g = r2->next("gps");
  ASSERT_TRUE(g.ok() && g->has_value());
  EXPECT_EQ((*g)->id, ofSensor(all, "gps").front().id);
  EXPECT_FALSE(r2->next("lidar").ok());
}

TEST(KaistReaderTest, EncoderIntegratesStraightLineAndArcExactly) {
  auto r = openOk(optionsFor(writeSequence("encoder")));
  ASSERT_TRUE(r && r->encoderParameters());
  EXPECT_DOUBLE_EQ(r->encoderParameters()->wheel_base, kWheelBase);
  const auto enc = ofSensor(drain(*r), "encoder");
  ASSERT_EQ(enc.size(), static_cast<std::size_t>(kStraightSteps + kArcSteps + 1));
  const double per_tick = kPi * kDiameter / kResolution;
  // Straight: x = 100 ticks per step, y = theta = 0.
  for (int k = 0; k <= kStraightSteps; ++k) {
    EXPECT_NEAR(value(enc[k], "x"), 100.0 * k * per_tick, 1e-12) << k;
    EXPECT_EQ(value(enc[k], "y"), 0.0);
    EXPECT_EQ(value(enc[k], "theta"), 0.0);
    EXPECT_EQ(value(enc[k], "left_count"), 100.0 * k);
  }
  // Arc of radius R = ds / dtheta from (x_s, 0, 0): theta = m dtheta,
  // x = x_s + R sin(theta), y = R (1 - cos(theta)).
  const double x_s = 100.0 * kStraightSteps * per_tick;
  const double ds = 100.0 * per_tick, dtheta = 40.0 * per_tick / kWheelBase, R = ds / dtheta;
  for (int m = 1; m <= kArcSteps; ++m) {
    const core::Element& e = enc[kStraightSteps + m];
    const double th = m * dtheta;
    EXPECT_NEAR(value(e, "theta"), th, 1e-13) << m;
    EXPECT_NEAR(value(e, "x"), x_s + R * std::sin(th), 1e-12) << m;
    EXPECT_NEAR(value(e, "y"), R * (1.0 - std::cos(th)), 1e-12) << m;
    EXPECT_EQ(value(e, "right_count"), 100.0 * kStraightSteps + 120.0 * m);
  }
}

// The odometry plugin reads the encoder records as they are (x, y, theta).
TEST(KaistReaderTest, OdometryPluginConsumesEncoderRecords) {
  auto r = openOk(optionsFor(writeSequence("odometry")));
  OdometryOptions o;
  o.sensors = {"encoder"};
  auto odo = OdometryPlugin::create("wheels", o);
  ASSERT_TRUE(odo.ok()) << odo.error();
  const auto enc = ofSensor(drain(*r), "encoder");
  for (const auto& e : enc) ASSERT_TRUE((*odo)->process(e).ok());
  EXPECT_EQ((*odo)->numSamples(), enc.size());
  auto last = (*odo)->poseAt(enc.back().stamp);
  ASSERT_TRUE(last);
  EXPECT_NEAR(last->translation().x(), value(enc.back(), "x"), 1e-12);
  EXPECT_NEAR(last->translation().y(), value(enc.back(), "y"), 1e-12);
}

TEST(KaistReaderTest, EncoderParametersAreParsedNotAssumed) {
  const fs::path dir = testing::scratchDir("kaist_encparam");
  write(dir / "EncoderParameter.txt",
        "Encoder parameter\nEncoder resolution: 4096\nEncoder left wheel diameter: 0.623022\n"
        "Encoder right wheel diameter: 0.622356\nEncoder wheel base: 1.5285\n");
  auto p = readKaistEncoderParameters(dir / "EncoderParameter.txt");
  ASSERT_TRUE(p.ok()) << p.error();
  EXPECT_EQ(p->resolution, 4096.0);
  EXPECT_EQ(p->left_wheel_diameter, 0.623022);
  EXPECT_EQ(p->right_wheel_diameter, 0.622356);
  EXPECT_EQ(p->wheel_base, 1.5285);
  write(dir / "Missing.txt", "Encoder resolution: 4096\nEncoder left wheel diameter: 0.6\n"
                             "Encoder right wheel diameter: 0.6\n");
  EXPECT_THAT(testing::errorOf(readKaistEncoderParameters(dir / "Missing.txt")),
              HasSubstr("Missing.txt: no 'Encoder wheel base: <number>' line"));
  write(dir / "Bad.txt", "Encoder resolution: -3\n");
  EXPECT_THAT(readKaistEncoderParameters(dir / "Bad.txt").error(),
              HasSubstr("Bad.txt:1: Encoder resolution: expected a positive number, found '-3'"));
}

TEST(KaistReaderTest, ImuBothVersions) {
  for (bool full : {true, false}) {
    auto r = openOk(optionsFor(writeSequence(full ? "imu17" : "imu8", full)));
    ASSERT_TRUE(r);
    const auto imu = ofSensor(drain(*r), "imu");
    ASSERT_EQ(imu.size(), 1u);
    auto s = imu[0].rawAs<core::ImuSample>();
    ASSERT_TRUE(s);
    ASSERT_TRUE(s->orientation_xyzw);
    EXPECT_NEAR((*s->orientation_xyzw)(2), std::sin(kPi / 8), 1e-15);
    EXPECT_NEAR((*s->orientation_xyzw)(3), std::cos(kPi / 8), 1e-15);
    EXPECT_EQ(s->angular_velocity.has_value(), full);
    EXPECT_EQ(s->linear_acceleration.has_value(), full);
    if (full) {
      EXPECT_EQ(*s->angular_velocity, Eigen::Vector3d(0.01, -0.02, 0.3));
      EXPECT_EQ(*s->linear_acceleration, Eigen::Vector3d(0.1, 0.2, 9.81));
    }
  }
}

TEST(KaistReaderTest, FogAndAltimeter) {
  auto r = openOk(optionsFor(writeSequence("fog")));
  const auto all = drain(*r);
  const auto fog = ofSensor(all, "fog");
  ASSERT_EQ(fog.size(), 1u);
  EXPECT_EQ(value(fog[0], "d_roll"), 0.0001);
  EXPECT_EQ(value(fog[0], "d_pitch"), -0.0002);
  EXPECT_EQ(value(fog[0], "d_yaw"), 0.0003);
  const auto alt = ofSensor(all, "altimeter");
  ASSERT_EQ(alt.size(), 1u);
  EXPECT_EQ(value(alt[0], "altitude"), 31.25);
}

TEST(KaistReaderTest, GpsFixesInLocalEnuFromTheFirstFix) {
  auto r = openOk(optionsFor(writeSequence("gps")));
  ASSERT_TRUE(r && r->enuOrigin());
  EXPECT_NEAR(r->enuOrigin()->latitude_deg, kOrigin.latitude_deg, 1e-12);
  const auto all = drain(*r);
  const auto gps = ofSensor(all, "gps");
  ASSERT_EQ(gps.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(value(gps[i], "x"), kGpsEnu[i].x(), 1e-6) << i;
    EXPECT_NEAR(value(gps[i], "y"), kGpsEnu[i].y(), 1e-6) << i;
    EXPECT_NEAR(value(gps[i], "z"), kGpsEnu[i].z(), 1e-6) << i;
    EXPECT_DOUBLE_EQ(value(gps[i], "sigma_x"), 0.5);
    EXPECT_DOUBLE_EQ(value(gps[i], "sigma_y"), 0.6);
    EXPECT_DOUBLE_EQ(value(gps[i], "sigma_z"), 1.0);
  }
  const auto vrs = ofSensor(all, "vrs_gps");
  ASSERT_EQ(vrs.size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(value(vrs[i], "x"), kVrsEnu[i].x(), 1e-6) << i;
    EXPECT_NEAR(value(vrs[i], "y"), kVrsEnu[i].y(), 1e-6) << i;
    EXPECT_EQ(value(vrs[i], "sigma_x"), 0.03);  // lon_std: east
    EXPECT_EQ(value(vrs[i], "sigma_y"), 0.02);  // lat_std: north
    EXPECT_EQ(value(vrs[i], "sigma_z"), 0.05);
    EXPECT_EQ(value(vrs[i], "utm_x"), 332997.1);
  }
  EXPECT_EQ(value(vrs[0], "fix_state"), 4.0);
  EXPECT_EQ(value(vrs[1], "fix_state"), 1.0);
}

TEST(KaistReaderTest, EnuOriginParameterAndVrsFixOnly) {
  const fs::path root = writeSequence("gps_params");
  core::PluginRegistry registry;
  ASSERT_TRUE(registerKaistReader(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", root.string());
  p.set("sensors", "gps,vrs_gps");
  const core::Geodetic shifted = core::LocalEnu(kOrigin).toGeodetic({-100.0, 50.0, 0.0});
  p.set("enu_origin",
        std::vector<double>{shifted.latitude_deg, shifted.longitude_deg, shifted.altitude_m});
  p.set("vrs_fix_only", true);
  auto made = registry.createDatasetReader("kaist", "dataset", p);
  ASSERT_TRUE(made.ok()) << made.error();
  auto& reader = static_cast<KaistReader&>(**made);
  EXPECT_EQ(reader.sensors(), (std::vector<std::string>{"gps", "vrs_gps"}));
  const auto all = drain(reader);
  ASSERT_EQ(all.size(), 4u);  // 3 gps + the one RTK-fixed vrs row
  EXPECT_EQ(reader.stats().vrs_not_fixed, 1u);
  // The same fixes in the ENU frame of the given origin (a tangent plane
  // 112 m away: close to, but not exactly, a shift by (100, -50)).
  const core::LocalEnu from(kOrigin), to(shifted);
  const Eigen::Vector3d gps1 = to.toEnu(from.toGeodetic(kGpsEnu[1]));
  const Eigen::Vector3d vrs0 = to.toEnu(from.toGeodetic(kVrsEnu[0]));
  EXPECT_NEAR(gps1.x(), 110.0, 1e-2);
  EXPECT_NEAR(value(ofSensor(all, "gps")[1], "x"), gps1.x(), 1e-6);
  EXPECT_NEAR(value(ofSensor(all, "gps")[1], "y"), gps1.y(), 1e-6);
  EXPECT_NEAR(value(ofSensor(all, "gps")[1], "z"), gps1.z(), 1e-6);
  EXPECT_NEAR(value(ofSensor(all, "vrs_gps")[0], "x"), vrs0.x(), 1e-6);
  EXPECT_NEAR(value(ofSensor(all, "vrs_gps")[0], "y"), vrs0.y(), 1e-6);

  core::ParameterMap bad("dataset.params");
  bad.set("path", root.string());
  bad.set("sensors", "gsp", 7);
  EXPECT_THAT(registry.createDatasetReader("kaist", "dataset", bad).error(),
              HasSubstr("dataset.params.sensors (line 7): unknown sensor 'gsp'; did you mean 'gps'?"));
}

TEST(KaistReaderTest, VelodyneCloudIsLoadedLazily) {
  const fs::path root = writeSequence("cloud");
  auto r = openOk(optionsFor(root));
  core::ReaderOptions ro;
  ro.load_raw = false;
  ASSERT_TRUE(r->setOptions(ro).ok());
  auto clouds = ofSensor(drain(*r), "velodyne_left");
  ASSERT_EQ(clouds.size(), 1u);
  core::Element& e = clouds[0];
  EXPECT_FALSE(e.hasRaw());
  ASSERT_TRUE(r->load(e).ok());
  auto cloud = e.rawAs<core::PointCloud>();
  ASSERT_TRUE(cloud);
  ASSERT_EQ(cloud->size(), 3u);
  EXPECT_EQ(cloud->points[1], Eigen::Vector3f(-4.5f, 0.25f, 1e3f));
  EXPECT_EQ(cloud->intensity[2], 255.0f);
  EXPECT_EQ(cloud->width, 3u);

  // A truncated file and a missing file are load() errors naming the file.
  const fs::path bin = root / "sensor_data" / "VLP_left" / (ns(63) + ".bin");
  write(bin, cloudBytes().substr(0, 20));
  e.release();
  const core::Status truncated = r->load(e);
  ASSERT_FALSE(truncated.ok());
  EXPECT_THAT(truncated.message(), HasSubstr(bin.string() + ": size 20 bytes is not a multiple of 16"));
  fs::remove(bin);
  const core::Status missing = r->load(e);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.message(), HasSubstr(bin.string() + ": cannot open the scan"));
}

TEST(KaistReaderTest, ExtrinsicsFromCalibration) {
  auto r = openOk(optionsFor(writeSequence("calib")));
  const auto ex = r->sensorExtrinsics();
  ASSERT_EQ(ex.count("velodyne_left"), 1u);
  ASSERT_EQ(ex.count("imu"), 1u);
  EXPECT_EQ(ex.count("velodyne_right"), 0u);  // no such sensor in the sequence
  const core::Pose3& T = ex.at("velodyne_left");
  EXPECT_EQ(T.translation(), Eigen::Vector3d(0.8349, -0.0127, 1.7642));
  const Eigen::Matrix3d R = T.rotationMatrix();
  EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR(R(1, 0), 1.0, 1e-6);  // yaw +90 deg: x_sensor -> y_vehicle
  // p_vehicle = R p_sensor + T.
  const Eigen::Vector3d p = T * Eigen::Vector3d(1, 0, 0);
  EXPECT_NEAR(p.x(), 0.8349, 1e-6);
  EXPECT_NEAR(p.y(), 0.9873, 1e-6);
}

TEST(KaistReaderTest, BadExtrinsicFilesAreErrors) {
  const fs::path dir = testing::scratchDir("kaist_extrinsic");
  write(dir / "Skewed.txt", "a\nb\nRPY: 0 0 0\nR: 1 0.1 0 0 1 0 0 0 1\nT: 0 0 0\n");
  EXPECT_THAT(readKaistExtrinsic(dir / "Skewed.txt").error(),
              HasSubstr("Skewed.txt:4: R is not a rotation (max |R^T R - I| = 0.1"));
  write(dir / "Mirror.txt", "R: -1 0 0 0 1 0 0 0 1\nT: 0 0 0\n");
  EXPECT_THAT(readKaistExtrinsic(dir / "Mirror.txt").error(), HasSubstr("det = -1"));
  write(dir / "NoT.txt", "R: 1 0 0 0 1 0 0 0 1\n");
  EXPECT_THAT(readKaistExtrinsic(dir / "NoT.txt").error(), HasSubstr("NoT.txt: no 'T:' line"));
  write(dir / "Short.txt", "R: 1 0 0 0 1 0 0 0\nT: 0 0 0\n");
  EXPECT_THAT(readKaistExtrinsic(dir / "Short.txt").error(),
              HasSubstr("Short.txt:1: R: expects 9 numbers, found 8"));
  // Inside a sequence the error stops open().
  const fs::path root = writeSequence("calib_bad");
  write(root / "calibration" / "Vehicle2IMU.txt", "R: 2 0 0 0 1 0 0 0 1\nT: 0 0 0\n");
  EXPECT_THAT(openError(optionsFor(root)), HasSubstr("Vehicle2IMU.txt:1: R is not a rotation"));
}

TEST(KaistReaderTest, GlobalPoseThroughReadTrajectory) {
  const fs::path root = writeSequence("gt");
  auto r = openOk(optionsFor(root));
  ASSERT_TRUE(r->groundTruthPath());
  io::TrajectoryReadStats stats;
  auto traj = io::readTrajectory(*r->groundTruthPath(), io::TrajectoryReadOptions(), &stats);
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_EQ(stats.format, io::TrajectoryFormat::kKaist);
  ASSERT_EQ(traj->size(), 2u);
  const auto& p0 = *traj->begin();
  EXPECT_EQ(p0.stamp, Timestamp(kT0));
  EXPECT_EQ(p0.pose.translation(), Eigen::Vector3d(332997.123456789, 4140823.987654321, 19.5));
  const auto& p1 = *std::next(traj->begin());
  EXPECT_NEAR(p1.pose.rotationMatrix()(1, 0), 1.0, 1e-15);  // yaw +90 deg
  io::TrajectoryReadOptions kaist;
  kaist.format = io::TrajectoryFormat::kKaist;
  EXPECT_THAT(
      testing::errorOf(io::parseTrajectory(ns(0) + ",1,0,0,1,0,1,0\n", "global_pose.csv", kaist)),
      HasSubstr("global_pose.csv:1: KAIST global_pose expects 13 "
                "comma-separated values"));
  EXPECT_THAT(io::parseTrajectory("1.5,1,0,0,1,0,1,0,2,0,0,1,3\n", "g.csv", kaist).error(),
              HasSubstr("g.csv:1: stamp is '1.5', expected integer nanoseconds"));
  // No global_pose.csv: no ground truth.
  fs::remove(root / "global_pose.csv");
  EXPECT_FALSE(r->groundTruthPath().has_value());
}

TEST(KaistReaderTest, SensorsParameterAndMissingFiles) {
  const fs::path root = writeSequence("select");
  KaistOptions o = optionsFor(root);
  o.sensors = {"encoder", "fog"};
  auto r = openOk(o);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"encoder", "fog"}));
  EXPECT_EQ(drain(*r).size(), 32u);
  EXPECT_GT(r->stats().ignored_events, 0u);
  EXPECT_TRUE(r->sensorExtrinsics().empty());  // neither has a Vehicle2*.txt here
  // An optional file may be missing; a requested one may not.
  fs::remove(root / "sensor_data" / "fog.csv");
  EXPECT_THAT(openError(o), HasSubstr("sensor 'fog': no file " +
                                      (root / "sensor_data" / "fog.csv").string()));
  auto all = openOk(optionsFor(root));
  EXPECT_EQ(all->sensors().size(), 6u);
  fs::remove(root / "calibration" / "EncoderParameter.txt");
  EXPECT_THAT(openError(optionsFor(root)), HasSubstr("cannot open"));
  EXPECT_THAT(openError(optionsFor(root / "nope")), HasSubstr("does not exist"));
  fs::remove(root / "sensor_data" / "data_stamp.csv");
  EXPECT_THAT(openError(optionsFor(root)), HasSubstr("data_stamp.csv"));
}

// Replaces line `line` (1-based) of `file` with `text` ("" deletes it).
void replaceLine(const fs::path& file, int line, const std::string& text) {
  std::ifstream in(file);
  std::string out, l;
  for (int k = 1; std::getline(in, l); ++k) {
    if (k != line) {
      out += l + "\n";
    } else if (!text.empty()) {
      out += text + "\n";
    }
  }
  in.close();
  write(file, out);
}

TEST(KaistReaderTest, MalformedRowsNameFileAndLine) {
  struct Case {
    const char* file;
    int line;
    std::string text;
    const char* message;
  };
  const Case cases[] = {
      {"encoder.csv", 3, ns(20) + ",200",
       "encoder.csv:3: expected 3 comma-separated fields (stamp,left_count,right_count), found 2"},
      {"encoder.csv", 3, ns(20) + ",2.5,200", "encoder.csv:3: left_count and right_count must be "
                                              "integer tick counts"},
      {"encoder.csv", 2, "12.5,1,1", "encoder.csv:2: stamp '12.5' is not an integer number of "
                                     "nanoseconds"},
      {"fog.csv", 1, ns(52) + ",0.1,abc,0.3", "fog.csv:1: field 3: 'abc' is not a finite number"},
      {"xsens_imu.csv", 1, ns(51) + ",0,0,0,1,0,0,0,1", "xsens_imu.csv:1: expected 8 (orientation "
                                                        "only) or 17 (full IMU)"},
      {"xsens_imu.csv", 1, ns(51) + ",0,0,0,2,0,0,0", "xsens_imu.csv:1: qx,qy,qz,qw has norm 2"},
      {"gps.csv", 2, ns(81) + ",37.5,127,20,0,0,0,0,0.36,0,0,0,1",
       "gps.csv:2: the covariance c0..c8 needs positive diagonal entries"},
      {"gps.csv", 1, ns(71) + ",97.5,127,20,0.25,0,0,0,0.36,0,0,0,1",
       "gps.csv:1: latitude/longitude 97.5, 127 out of range"},
      {"vrs_gps.csv", 1, ns(72) + ",37.5,127,1,2,20,4,12,0.8,0,0.03,0.05,1,0,0,0,A",
       "vrs_gps.csv:1: lat_std, lon_std and altitude_std must be > 0 m"},
      {"data_stamp.csv", 2, ns(10) + ",encoder,extra",
       "data_stamp.csv:2: expected 2 comma-separated fields (stamp,sensor_name), found 3"},
      {"data_stamp.csv", 2, ns(10) + ",lidar", "data_stamp.csv:2: unknown sensor name 'lidar'"},
  };
  for (const Case& c : cases) {
    const fs::path root = writeSequence("malformed");
    replaceLine(root / "sensor_data" / c.file, c.line, c.text);
    const std::string e = openError(optionsFor(root));
    EXPECT_THAT(e, HasSubstr(c.message)) << c.file << ":" << c.line;
  }
  // An event whose row does not exist.
  const fs::path root = writeSequence("missing_row");
  replaceLine(root / "sensor_data" / "data_stamp.csv", 2, ns(15) + ",encoder");
  EXPECT_THAT(openError(optionsFor(root)),
              HasSubstr("data_stamp.csv:2: event 'encoder' at stamp " + ns(15) +
                        " ns has no row in encoder.csv"));
  auto r = openOk(optionsFor(root, io::OrderPolicy::kSkip));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->stats().missing_rows, 1u);
  EXPECT_EQ(r->stats().unlisted_rows, 1u);  // the encoder row at +10 ms is now unlisted
}

TEST(KaistReaderTest, UnsortedAndDuplicateStampsUnderEachPolicy) {
  // Sensor file: two encoder rows swapped.
  const fs::path root = writeSequence("unsorted");
  const fs::path enc = root / "sensor_data" / "encoder.csv";
  replaceLine(enc, 2, ns(20) + ",200,200");
  replaceLine(enc, 3, ns(10) + ",100,100");
  EXPECT_THAT(openError(optionsFor(root)),
              HasSubstr("encoder.csv:3: stamp " + ns(10) + " ns is before the one at line 2 (" +
                        ns(20) + " ns); stamps must increase"));
  const auto reordered =
      omnimapper::testing::openAndDrain<KaistReader>(optionsFor(root, io::OrderPolicy::kReorder));
  EXPECT_EQ(reordered.stats.reordered, 2u);
  const auto enc_elems = ofSensor(reordered.elements, "encoder");
  ASSERT_GE(enc_elems.size(), 3u);
  EXPECT_NEAR(value(enc_elems[2], "x"), 200 * kPi * kDiameter / kResolution, 1e-12);
  auto skipped = openOk(optionsFor(root, io::OrderPolicy::kSkip));
  ASSERT_TRUE(skipped);
  EXPECT_EQ(skipped->stats().dropped_unsorted, 1u);
  EXPECT_EQ(skipped->stats().missing_rows, 1u);  // its data_stamp event lost its row

  // data_stamp.csv: a repeated event and an event before its predecessor.
  const fs::path root2 = writeSequence("dup_events");
  const fs::path ds = root2 / "sensor_data" / "data_stamp.csv";
  replaceLine(ds, 3, ns(10) + ",encoder");
  EXPECT_THAT(openError(optionsFor(root2)),
              HasSubstr("data_stamp.csv:3: event 'encoder' at stamp " + ns(10) + " ns repeats"));
  auto dup = openOk(optionsFor(root2, io::OrderPolicy::kSkip));
  ASSERT_TRUE(dup);
  EXPECT_EQ(dup->stats().dropped_duplicates, 1u);
  const fs::path root3 = writeSequence("unsorted_events");
  const fs::path ds3 = root3 / "sensor_data" / "data_stamp.csv";
  replaceLine(ds3, 2, ns(20) + ",encoder");
  replaceLine(ds3, 3, ns(10) + ",encoder");
  EXPECT_THAT(openError(optionsFor(root3)),
              HasSubstr("data_stamp.csv:3: stamp " + ns(10) + " ns is before the one at line 2"));
  const auto re =
      omnimapper::testing::openAndDrain<KaistReader>(optionsFor(root3, io::OrderPolicy::kReorder));
  EXPECT_EQ(re.stats.reordered, 2u);
  const auto& all = re.elements;
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_LE(all[i - 1].stamp, all[i].stamp);
}

}  // namespace
}  // namespace omnimapper::plugins
