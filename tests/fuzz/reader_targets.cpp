// Fuzz entries of the dataset readers: each writes the input's parts into the
// folder layout its reader expects (fuzz_folder.h), opens the reader through
// the plugin registry (so the parameter parsing is the runner's) and reads
// every element eagerly, plus a few per-sensor reads, the extent and the
// ground truth -- the calls the runner makes on a dataset.
#include <algorithm>
#include <cctype>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "fuzz_folder.h"
#include "fuzz_targets.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/carmen_reader.h"
#include "omnimapper/plugins/csv_log_reader.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "omnimapper/plugins/g2o_graph_reader.h"
#include "omnimapper/plugins/kaist_reader.h"
#include "omnimapper/plugins/kitti_velodyne_reader.h"
#include "omnimapper/plugins/pcd_sequence_reader.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/plugins/seven_scenes_reader.h"
#include "omnimapper/plugins/tum_rgbd_reader.h"

namespace omnimapper::fuzz {

namespace fs = std::filesystem;

namespace {

// Bounds the work per input: a fuzz input of a few kB holds fewer elements.
constexpr std::size_t kMaxElements = 100000;

const core::PluginRegistry& readers() {
  static const core::PluginRegistry registry = [] {
    core::PluginRegistry r;
    // Registration errors are programming errors; the harness would then
    // report every input as rejected, which fuzz_regression_test catches.
    (void)plugins::registerCarmenReader(r);
    (void)plugins::registerTumRgbdReader(r);
    (void)plugins::registerPcdSequenceReader(r);
    (void)plugins::registerKaistReader(r);
    (void)plugins::registerCsvLogReader(r);
    (void)plugins::registerKittiVelodyneReader(r);
    (void)plugins::registerSevenScenesReader(r);
    (void)plugins::registerRedwoodReader(r);
    (void)plugins::registerEurocReader(r);
    (void)plugins::registerG2oGraphPlugins(r);
    return r;
  }();
  return registry;
}

// The policy varies with the input length, so the corpus covers all three
// without spending input bytes on it.
const char* policyFor(std::size_t size) {
  static const char* const kPolicies[] = {"fail", "skip", "reorder"};
  return kPolicies[size % 3];
}

bool isPresent(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

FuzzOutcome readAll(const std::string& type, const core::ParameterMap& params) {
  FuzzOutcome out;
  auto opened = readers().createDatasetReader(type, "fuzz", params);
  if (!opened.ok()) {
    out.error = opened.error();
    return out;
  }
  core::DatasetReader& reader = **opened;
  (void)reader.extent();
  (void)reader.sensorExtrinsics();
  (void)reader.groundTruth();
  if (auto gt = reader.groundTruthPath()) (void)io::readTrajectory(*gt);
  out.ok = true;
  while (out.elements < kMaxElements) {
    auto e = reader.next();
    if (!e.ok()) {
      out.ok = false;
      out.error = e.error();
      break;
    }
    if (!e->has_value()) break;
    ++out.elements;
  }
  // Per-sensor cursors run independently of next()'s.
  for (const std::string& sensor : reader.sensors()) {
    for (int i = 0; i < 3; ++i) {
      auto e = reader.next(sensor);
      if (!e.ok() || !e->has_value()) break;
      core::Element element = std::move(**e);
      (void)reader.load(element);
    }
  }
  return out;
}

core::ParameterMap folderParams(const fs::path& folder, std::size_t size) {
  core::ParameterMap p("dataset");
  p.set("path", folder.string());
  p.set("error_policy", policyFor(size));
  return p;
}

// The RGB-D image folders (7-Scenes, Redwood): the seeds' 4x4 images, both missing-pose policies.
core::ParameterMap imageFolderParams(const fs::path& folder, std::size_t size) {
  core::ParameterMap p = folderParams(folder, size);
  p.set("width", 4);
  p.set("height", 4);
  p.set("missing_pose", size % 2 == 0 ? "error" : "skip");
  return p;
}

}  // namespace

FuzzOutcome fuzzCarmen(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(data, size, {"log.clf", "ground_truth.tum"});
  core::ParameterMap p = folderParams(dir / "log.clf", size);
  return readAll("carmen", p);
}

FuzzOutcome fuzzTumRgbd(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(
      data, size,
      {"rgb.txt", "depth.txt", "rgb/1.png", "depth/1.png", "accelerometer.txt", "groundtruth.txt"});
  core::ParameterMap p = folderParams(dir, size);
  // Explicit intrinsics take any image size; the cloud exercises back-projection.
  p.set("fx", 2.0);
  p.set("fy", 2.0);
  p.set("cx", 1.5);
  p.set("cy", 1.5);
  p.set("cloud", true);
  return readAll("tum_rgbd", p);
}

FuzzOutcome fuzzPcdSequence(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(data, size, {"1.0.pcd", "2.0.pcd", "poses.txt"});
  core::ParameterMap p = folderParams(dir, size);
  if (isPresent(dir / "poses.txt")) p.set("poses", "poses.txt");
  return readAll("pcd_sequence", p);
}

FuzzOutcome fuzzKaist(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(
      data, size,
      {"sensor_data/data_stamp.csv", "sensor_data/encoder.csv", "calibration/EncoderParameter.txt",
       "sensor_data/xsens_imu.csv", "sensor_data/fog.csv", "sensor_data/altimeter.csv",
       "sensor_data/gps.csv", "sensor_data/vrs_gps.csv", "sensor_data/VLP_left_stamp.csv",
       "sensor_data/VLP_left/scan.bin", "calibration/Vehicle2LeftVLP.txt", "global_pose.csv",
       "calibration/Vehicle2IMU.txt"});
  // A scan is named after its stamp: the first field of VLP_left_stamp.csv.
  const fs::path scan = dir / "sensor_data/VLP_left/scan.bin";
  if (isPresent(scan)) {
    std::ifstream in(dir / "sensor_data/VLP_left_stamp.csv");
    std::string stamp;
    std::getline(in, stamp, ',');
    stamp.erase(std::find_if(stamp.begin(), stamp.end(),
                             [](unsigned char c) { return std::isdigit(c) == 0; }),
                stamp.end());
    std::error_code ec;
    if (!stamp.empty() && stamp.size() <= 19)
      fs::rename(scan, scan.parent_path() / (stamp + ".bin"), ec);
  }
  core::ParameterMap p = folderParams(dir, size);
  return readAll("kaist", p);
}

FuzzOutcome fuzzCsvLog(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(data, size, {"odometry.csv", "gps.csv", "ground_truth.tum"});
  return readAll("csv_log", folderParams(dir, size));
}

FuzzOutcome fuzzKittiVelodyne(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(
      data, size,
      {"velodyne/000000.bin", "velodyne/000001.bin", "times.txt", "calib.txt", "poses.txt"});
  core::ParameterMap p = folderParams(dir, size);
  if (isPresent(dir / "poses.txt")) {
    p.set("ground_truth", "poses.txt");
    p.set("ground_truth_dir", (dir / "gt_cache").string());
  }
  return readAll("kitti_velodyne", p);
}

FuzzOutcome fuzzSevenScenes(const std::uint8_t* data, std::size_t size) {
  const fs::path dir =
      writeParts(data, size,
                 {"frame-000000.depth.png", "frame-000000.color.png", "frame-000000.pose.txt",
                  "frame-000001.depth.png", "frame-000001.color.png", "frame-000001.pose.txt"});
  return readAll("seven_scenes", imageFolderParams(dir, size));
}

FuzzOutcome fuzzRedwood(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(data, size,
                                  {"depth/00000.png", "image/00000.png", "scene-traj.txt",
                                   "depth/00001.png", "image/00001.png"});
  return readAll("redwood", imageFolderParams(dir, size));
}

FuzzOutcome fuzzEuroc(const std::uint8_t* data, std::size_t size) {
  const fs::path dir =
      writeParts(data, size, {"mav0/imu0/data.csv", "mav0/gt0/data.csv", "mav0/imu0/sensor.yaml"});
  return readAll("euroc", folderParams(dir, size));
}

FuzzOutcome fuzzG2oReader(const std::uint8_t* data, std::size_t size) {
  const fs::path dir = writeParts(data, size, {"graph.g2o"});
  core::ParameterMap p = folderParams(dir / "graph.g2o", size);
  p.set("repair_information", size % 2 == 0);
  return readAll("g2o_graph", p);
}

}  // namespace omnimapper::fuzz
