// The written datasets: every file is parsed back with small direct parsers
// (the CARMEN, KAIST, TUM RGB-D and PCD readers are written elsewhere) or
// with io::readTrajectory; the same seed gives identical bytes, another seed
// other noise; without noise the files agree with the ground truth.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <tuple>

#include "omnimapper/core/math/geodetic.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/sim/scenario.h"
#include "omnimapper/sim/sensor_models.h"
#include "omnimapper/sim/simulator.h"
#include "cli_test_util.h"
#include "surface_distance.h"
#include "text_file_util.h"

namespace omnimapper::sim {
namespace {

namespace fs = std::filesystem;

using omnimapper::testing::fileLines;
using omnimapper::testing::slurp;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) {
    out.push_back(item);
  }
  return out;
}

std::vector<std::string> words(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string w; ss >> w;) {
    out.push_back(w);
  }
  return out;
}

SimConfig smallConfig(std::uint64_t seed, double noise) {
  SimConfig c;
  c.world = "office";
  c.sensors = {"laser2d", "odometry", "lidar3d", "imu", "gps", "rgbd"};
  c.seed = seed;
  c.noise_scale = noise;
  c.trajectory.duration_s = 6.0;
  c.lidar3d.max_scans = 3;
  c.lidar3d.azimuth_step_deg = 1.0;
  c.rgbd.width = 80;
  c.rgbd.height = 60;
  c.rgbd.max_frames = 4;
  if (noise == 0.0) {
    c.laser2d.max_range = 10.0;  // so that some beams see nothing
  }
  return c;
}

class SimOutput : public ::testing::Test {
 protected:
  // One folder per process: ctest runs the tests of this suite in parallel processes.
  static fs::path root() { return root_; }
  static void SetUpTestSuite() {
    root_ = omnimapper::testing::freshTempDir("sim_output_test");
    for (const auto& [name, seed, noise] : {std::tuple<const char*, int, double>{"a", 7, 1.0},
                                            {"b", 7, 1.0},
                                            {"c", 8, 1.0},
                                            {"exact", 7, 0.0}}) {
      const auto r = simulate(smallConfig(static_cast<std::uint64_t>(seed), noise), root() / name);
      ASSERT_TRUE(r.ok()) << r.error();
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root()); }
  static fs::path dir(const char* name) { return root() / name; }
  static inline fs::path root_;
};

const std::regex kSeconds6("^[0-9]+\\.[0-9]{6}$");

TEST_F(SimOutput, CarmenLogParses) {
  const auto log = fileLines(dir("a") / "carmen" / "sim.log");
  int odom = 0, flaser = 0, param = 0;
  double last = -1.0;
  for (const std::string& l : log) {
    if (l.empty() || l[0] == '#') {
      continue;
    }
    const auto w = words(l);
    ASSERT_GE(w.size(), 4u) << l;
    // The last three fields: ipc_timestamp hostname logger_timestamp.
    ASSERT_TRUE(std::regex_match(w.back(), kSeconds6)) << l;
    ASSERT_EQ(w[w.size() - 2], "sim");
    ASSERT_EQ(w[w.size() - 3], w.back());
    const double t = std::stod(w.back());
    ASSERT_GE(t, last);
    last = t;
    if (w[0] == "PARAM") {
      ASSERT_EQ(w.size(), 6u) << l;
      if (w[1] == "robot_front_laser_max") {
        EXPECT_EQ(w[2], "30");
        ++param;
      }
    } else if (w[0] == "ODOM") {
      ASSERT_EQ(w.size(), 10u) << l;
      ++odom;
    } else if (w[0] == "FLASER") {
      ASSERT_EQ(w[1], "361");
      ASSERT_EQ(w.size(), 2u + 361u + 6u + 3u) << l;
      for (int i = 0; i < 361; ++i) {
        const double r = std::stod(w[2 + i]);
        ASSERT_GE(r, 0.0);
        ASSERT_LE(r, 30.0);
      }
      ++flaser;
    } else {
      FAIL() << "unexpected message " << l;
    }
  }
  EXPECT_EQ(param, 1);
  EXPECT_EQ(odom, 6 * 50 + 1);
  EXPECT_EQ(flaser, 6 * 10 + 1);
  // The repository's CARMEN trajectory reader takes it (laser poses of FLASER).
  const auto traj = io::readTrajectory(dir("a") / "carmen" / "sim.log");
  ASSERT_TRUE(traj.ok()) << traj.error();
  EXPECT_EQ(traj->size(), 61u);
}

TEST_F(SimOutput, CarmenGroundTruthMatchesTumAndExactLog) {
  const auto tum = io::readTrajectory(dir("a") / "carmen" / "ground_truth.tum");
  ASSERT_TRUE(tum.ok()) << tum.error();
  const auto gt_log = io::readTrajectory(dir("a") / "carmen" / "ground_truth.log");
  ASSERT_TRUE(gt_log.ok()) << gt_log.error();
  ASSERT_EQ(gt_log->size(), 61u);
  for (const auto& p : *gt_log) {
    const auto i = tum->find(p.stamp);
    ASSERT_TRUE(i) << p.stamp.toString();
    EXPECT_LT((tum->pose(*i).translation() - p.pose.translation()).norm(), 2e-6);
  }
  // 100 Hz base rate plus the laser stamps (all on the 100 Hz grid here).
  EXPECT_EQ(tum->size(), 601u);
  // Without noise the raw log's poses are the true ones, and empty beams read
  // exactly the max range (10 m in that run).
  const auto exact = io::readTrajectory(dir("exact") / "carmen" / "sim.log");
  ASSERT_TRUE(exact.ok());
  for (std::size_t k = 0; k < exact->size(); ++k) {
    EXPECT_LT((exact->pose(k).translation() - gt_log->pose(k).translation()).norm(), 2e-6);
  }
  bool any_max = false;
  for (const std::string& l : fileLines(dir("exact") / "carmen" / "sim.log")) {
    if (l.rfind("FLASER", 0) == 0 && l.find(" 10.000000 ") != std::string::npos) {
      any_max = true;
    }
  }
  EXPECT_TRUE(any_max);
}

TEST_F(SimOutput, KaistLayoutParses) {
  const fs::path k = dir("a") / "kaist";
  const fs::path d = k / "sensor_data";
  std::map<std::string, int> tokens;
  long long last = 0;
  for (const std::string& l : fileLines(d / "data_stamp.csv")) {
    const auto f = split(l, ',');
    ASSERT_EQ(f.size(), 2u) << l;
    const long long t = std::stoll(f[0]);
    ASSERT_GE(t, last);
    last = t;
    ++tokens[f[1]];
  }
  EXPECT_EQ(tokens["encoder"], 601);
  EXPECT_EQ(tokens["imu"], 601);
  EXPECT_EQ(tokens["gps"], 31);
  EXPECT_EQ(tokens["vrs"], 61);
  EXPECT_EQ(tokens["velodyne_left"], 3);
  EXPECT_EQ(tokens.size(), 5u);
  for (const auto& [file, cols, rows] :
       {std::tuple<const char*, std::size_t, std::size_t>{"encoder.csv", 3, 601},
        {"xsens_imu.csv", 17, 601},
        {"gps.csv", 13, 31},
        {"vrs_gps.csv", 17, 61}}) {
    const auto ls = fileLines(d / file);
    EXPECT_EQ(ls.size(), rows) << file;
    for (const std::string& l : ls) {
      ASSERT_EQ(split(l, ',').size(), cols) << file << ": " << l;
    }
  }
  EXPECT_EQ(split(fileLines(d / "vrs_gps.csv")[0], ',')[6], "4");  // RTK fix
  // Scans: one .bin per stamp, 16 bytes a point.
  const auto stamps = fileLines(d / "VLP_left_stamp.csv");
  ASSERT_EQ(stamps.size(), 3u);
  for (const std::string& s : stamps) {
    const fs::path bin = d / "VLP_left" / (s + ".bin");
    ASSERT_TRUE(fs::exists(bin)) << bin;
    EXPECT_GT(fs::file_size(bin), 16u * 1000u);
    EXPECT_EQ(fs::file_size(bin) % 16u, 0u);
  }
  // Calibration files.
  const auto vlp = fileLines(k / "calibration" / "Vehicle2LeftVLP.txt");
  ASSERT_EQ(vlp.size(), 5u);
  EXPECT_EQ(words(vlp[2]).size(), 4u);
  EXPECT_EQ(words(vlp[2])[0], "RPY:");
  EXPECT_EQ(words(vlp[3]).size(), 10u);
  EXPECT_EQ(words(vlp[3])[0], "R:");
  ASSERT_EQ(words(vlp[4]).size(), 4u);
  EXPECT_NEAR(std::stod(words(vlp[4])[3]), 1.7642, 1e-9);
  const auto enc = fileLines(k / "calibration" / "EncoderParameter.txt");
  ASSERT_EQ(enc.size(), 5u);
  EXPECT_EQ(enc[1], "Encoder resolution: 4096");
  EXPECT_EQ(enc[4].rfind("Encoder wheel base: ", 0), 0u);
  // global_pose.csv: 13 columns; its translation minus the first row's offset
  // follows ground_truth.tum.
  const auto gp = fileLines(k / "global_pose.csv");
  ASSERT_EQ(gp.size(), 601u);
  const auto tum = io::readTrajectory(k / "ground_truth.tum");
  ASSERT_TRUE(tum.ok()) << tum.error();
  const auto f0 = split(gp[0], ',');
  ASSERT_EQ(f0.size(), 13u);
  const Eigen::Vector3d off =
      Eigen::Vector3d(std::stod(f0[4]), std::stod(f0[8]), std::stod(f0[12])) -
      tum->pose(0).translation();
  EXPECT_GT(off.x(), 1e5);  // UTM easting
  EXPECT_GT(off.y(), 3e6);  // UTM northing
  for (const std::string& l : gp) {
    const auto f = split(l, ',');
    const auto i = tum->find(core::Timestamp(std::stoll(f[0])));
    ASSERT_TRUE(i);
    const Eigen::Vector3d p(std::stod(f[4]), std::stod(f[8]), std::stod(f[12]));
    EXPECT_LT((p - off - tum->pose(*i).translation()).norm(), 1e-5);
  }
}

TEST_F(SimOutput, KaistWithoutNoiseAgreesWithGroundTruth) {
  const fs::path k = dir("exact") / "kaist";
  const auto tum = io::readTrajectory(k / "ground_truth.tum");
  ASSERT_TRUE(tum.ok());
  const core::LocalEnu enu(core::Geodetic{36.37, 127.36, 60.0});
  for (const char* file : {"gps.csv", "vrs_gps.csv"}) {
    for (const std::string& l : fileLines(k / "sensor_data" / file)) {
      const auto f = split(l, ',');
      const double alt = std::stod(f[std::string(file) == "gps.csv" ? 3 : 5]);
      const Eigen::Vector3d p = enu.toEnu(core::Geodetic{std::stod(f[1]), std::stod(f[2]), alt});
      const auto i = tum->find(core::Timestamp(std::stoll(f[0])));
      ASSERT_TRUE(i);
      EXPECT_LT((p - tum->pose(*i).translation()).norm(), 2e-4)
          << file;  // printed to 1e-9 deg, 1e-4 m
    }
  }
  // Encoders: the ticks integrate (differential drive) to the true pose, up
  // to the tick quantisation (0.48 mm a tick).
  const double res = 4096, dl = 0.623479, dr = 0.622806, base = 1.52439;
  core::Pose2 pose =
      tum->pose(0).translation().head<2>().norm() > 0 ? core::Pose2(6.0, 9.5, 0.0) : core::Pose2();
  long long pl = 0, pr = 0;
  std::string last_stamp;
  for (const std::string& l : fileLines(k / "sensor_data" / "encoder.csv")) {
    const auto f = split(l, ',');
    const long long cl = std::stoll(f[1]), cr = std::stoll(f[2]);
    const double sl = (cl - pl) * M_PI * dl / res, sr = (cr - pr) * M_PI * dr / res;
    pose = pose * core::Pose2::Exp(core::Pose2::Tangent(0.5 * (sl + sr), 0.0, (sr - sl) / base));
    pl = cl;
    pr = cr;
    last_stamp = f[0];
  }
  const auto i = tum->find(core::Timestamp(std::stoll(last_stamp)));
  ASSERT_TRUE(i);
  EXPECT_LT((pose.translation() - tum->pose(*i).translation().head<2>()).norm(), 0.01);
  // IMU without noise: gravity along +z while the office floor is level.
  for (const std::string& l : fileLines(k / "sensor_data" / "xsens_imu.csv")) {
    const auto f = split(l, ',');
    ASSERT_NEAR(std::stod(f[13]), GroundTruth::kGravity, 1e-9);
    ASSERT_NEAR(std::stod(f[8]), 0.0, 1e-9);  // no roll rate on a level floor
  }
}

TEST_F(SimOutput, PcdFilesParseAndLieOnSurfaces) {
  const fs::path p = dir("exact") / "pcd";
  const auto poses = io::readTrajectory(p / "poses.txt");
  ASSERT_TRUE(poses.ok()) << poses.error();
  ASSERT_EQ(poses->size(), 3u);
  const auto gt = io::readTrajectory(p / "ground_truth.tum");
  ASSERT_TRUE(gt.ok());
  const auto world = makeScenario("office");
  ASSERT_TRUE(world.ok());
  for (const auto& sp : *poses) {
    const std::string name = sp.stamp.toString().substr(0, sp.stamp.toString().size() - 3) + ".pcd";
    const std::string data = slurp(p / name);
    ASSERT_FALSE(data.empty()) << name;
    const std::size_t end = data.find("DATA binary\n");
    ASSERT_NE(end, std::string::npos);
    const auto header = split(data.substr(0, end), '\n');
    std::map<std::string, std::string> h;
    for (const std::string& l : header) {
      if (l.empty() || l[0] == '#') {
        continue;
      }
      h[l.substr(0, l.find(' '))] = l.substr(l.find(' ') + 1);
    }
    EXPECT_EQ(h["VERSION"], "0.7");
    EXPECT_EQ(h["FIELDS"], "x y z intensity");
    EXPECT_EQ(h["SIZE"], "4 4 4 4");
    EXPECT_EQ(h["TYPE"], "F F F F");
    EXPECT_EQ(h["HEIGHT"], "1");
    const std::size_t n = std::stoul(h["POINTS"]);
    EXPECT_EQ(h["WIDTH"], h["POINTS"]);
    const std::size_t body = end + std::string("DATA binary\n").size();
    ASSERT_EQ(data.size(), body + 16 * n);
    // Noise off: odometry poses equal the ground truth, and the points land on the world.
    const auto i = gt->find(sp.stamp);
    ASSERT_TRUE(i);
    EXPECT_TRUE(sp.pose.isApprox(gt->pose(*i), 1e-6));
    for (std::size_t k = 0; k < n; k += 7) {
      float v[4];
      std::memcpy(v, data.data() + body + 16 * k, 16);
      const Eigen::Vector3d q(v[0], v[1], v[2]);
      ASSERT_LT(testing::surfaceDistance(world->world, gt->pose(*i) * q), 1e-4 + 1e-6 * q.norm());
    }
  }
}

// Width, height, bit depth and colour type from a PNG's IHDR chunk.
std::tuple<int, int, int, int> pngHeader(const std::string& png) {
  if (png.size() < 33 || png.compare(1, 3, "PNG") != 0 || png.compare(12, 4, "IHDR") != 0) {
    return {0, 0, 0, 0};
  }
  auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned char>(png[o]) << 24) |
           (static_cast<unsigned char>(png[o + 1]) << 16) |
           (static_cast<unsigned char>(png[o + 2]) << 8) | static_cast<unsigned char>(png[o + 3]);
  };
  return {be32(16), be32(20), static_cast<unsigned char>(png[24]),
          static_cast<unsigned char>(png[25])};
}

TEST_F(SimOutput, TumRgbdLayoutParses) {
  const fs::path t = dir("a") / "tum_rgbd";
  std::vector<double> rgb_t, depth_t;
  for (const auto& [file, folder, colour_type, bits, out] :
       {std::tuple<const char*, const char*, int, int, std::vector<double>*>{"rgb.txt", "rgb/", 2,
                                                                             8, &rgb_t},
        {"depth.txt", "depth/", 0, 16, &depth_t}}) {
    const auto ls = fileLines(t / file);
    ASSERT_EQ(ls.size(), 3u + 4u) << file;
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(ls[i][0], '#');
    }
    for (std::size_t i = 3; i < ls.size(); ++i) {
      const auto w = words(ls[i]);
      ASSERT_EQ(w.size(), 2u);
      ASSERT_TRUE(std::regex_match(w[0], kSeconds6)) << ls[i];
      EXPECT_EQ(w[1], folder + w[0] + ".png");
      const auto [wd, ht, bd, ct] = pngHeader(slurp(t / w[1]));
      EXPECT_EQ(wd, 80);
      EXPECT_EQ(ht, 60);
      EXPECT_EQ(bd, bits);
      EXPECT_EQ(ct, colour_type);
      out->push_back(std::stod(w[0]));
    }
  }
  for (std::size_t i = 0; i < rgb_t.size(); ++i) {
    EXPECT_GT(std::abs(depth_t[i] - rgb_t[i]), 0.0);
    EXPECT_LT(std::abs(depth_t[i] - rgb_t[i]), 0.02);
  }
  const auto acc = fileLines(t / "accelerometer.txt");
  ASSERT_EQ(acc.size(), 3u + 4u);
  EXPECT_EQ(words(acc[3]).size(), 4u);
  const auto gt = io::readTrajectory(t / "groundtruth.txt");
  ASSERT_TRUE(gt.ok()) << gt.error();
  const auto cam = fileLines(t / "camera.yaml");
  bool fx = false;
  for (const std::string& l : cam) {
    if (l.find("fx:") != std::string::npos) {
      EXPECT_NEAR(std::stod(l.substr(l.find(':') + 1)), 517.3 / 8, 1e-6);
      fx = true;
    }
  }
  EXPECT_TRUE(fx);
}

TEST_F(SimOutput, DepthPngBackProjectsOntoTheWorld) {
  const fs::path t = dir("exact") / "tum_rgbd";
  const auto gt = io::readTrajectory(t / "groundtruth.txt");
  ASSERT_TRUE(gt.ok());
  const auto world = makeScenario("office");
  const CameraIntrinsics K = CameraIntrinsics::freiburg1(80, 60);
  int checked = 0;
  for (std::size_t i = 3; i < fileLines(t / "depth.txt").size(); ++i) {
    const auto w = words(fileLines(t / "depth.txt")[i]);
    const cv::Mat d = cv::imread((t / w[1]).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(d.type(), CV_16UC1);
    const auto stamp = io::parseSecondsExact(w[0]);
    ASSERT_TRUE(stamp.ok());
    const auto j = gt->find(*stamp);
    ASSERT_TRUE(j) << w[0];
    const core::Pose3& T_wc = gt->pose(*j);
    for (int v = 0; v < d.rows; ++v) {
      for (int u = 0; u < d.cols; ++u) {
        const double z = d.at<std::uint16_t>(v, u) / 5000.0;
        if (z == 0.0) {
          continue;
        }
        const Eigen::Vector3d pc((u - K.cx) / K.fx * z, (v - K.cy) / K.fy * z, z);
        // Depth is quantised to 0.2 mm; the point moves by at most that along its ray.
        ASSERT_LT(testing::surfaceDistance(world->world, T_wc * pc), 2e-4);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 4 * 80 * 60 / 2);
}

std::map<std::string, std::string> tree(const fs::path& root) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) {
      files[fs::relative(e.path(), root).string()] = slurp(e.path());
    }
  }
  return files;
}

TEST_F(SimOutput, SameSeedSameBytesOtherSeedOtherNoise) {
  const auto a = tree(dir("a")), b = tree(dir("b")), c = tree(dir("c"));
  ASSERT_GT(a.size(), 30u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, content] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(content == b.at(name)) << name << " differs between two runs with the same seed";
  }
  for (const char* noisy :
       {"carmen/sim.log", "kaist/sensor_data/xsens_imu.csv", "kaist/sensor_data/gps.csv",
        "kaist/sensor_data/encoder.csv", "pcd/poses.txt", "tum_rgbd/accelerometer.txt"}) {
    EXPECT_NE(a.at(noisy), c.at(noisy)) << noisy;
  }
  for (const char* truth :
       {"carmen/ground_truth.tum", "kaist/global_pose.csv", "tum_rgbd/groundtruth.txt"}) {
    EXPECT_EQ(a.at(truth), c.at(truth)) << truth;
  }
}

TEST(SimConfigFile, UnknownKeysAndRangesAreErrorsWithTheLine) {
  const fs::path p =
      fs::temp_directory_path() / ("omnimapper_sim_cfg_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream(p) << "world: corridor\nsensors: [laser2d, imu]\nlaser2d:\n  range_sigma: 0.05\n"
                        "rgbd: {width: 160, height: 120}\n";
  }
  SimConfig c;
  ASSERT_TRUE(loadSimConfig(p, &c).ok()) << loadSimConfig(p, &c).message();
  EXPECT_EQ(c.world, "corridor");
  EXPECT_EQ(c.sensors, (std::vector<std::string>{"laser2d", "imu"}));
  EXPECT_DOUBLE_EQ(c.laser2d.range_sigma, 0.05);
  EXPECT_EQ(c.rgbd.width, 160);
  EXPECT_TRUE(c.validate().ok());
  c.noise_scale = 2.0;
  EXPECT_DOUBLE_EQ(c.scaledNoise().laser2d.range_sigma, 0.1);
  EXPECT_DOUBLE_EQ(c.scaledNoise().laser2d.max_range, 30.0);
  { std::ofstream(p) << "laser2d:\n  range_sigmaa: 0.05\n"; }
  core::Status s = loadSimConfig(p, &c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find(":2:"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("laser2d.range_sigmaa"), std::string::npos) << s.message();
  { std::ofstream(p) << "imu:\n  rate_hz: -3\n"; }
  s = loadSimConfig(p, &c);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("imu.rate_hz"), std::string::npos) << s.message();
  fs::remove(p);
  SimConfig bad;
  bad.sensors = {"sonar"};
  EXPECT_FALSE(bad.validate().ok());
}

}  // namespace
}  // namespace omnimapper::sim
