// KittiVelodyneReader ("kitti_velodyne"): a DatasetReader over a KITTI
// odometry sequence's Velodyne scans (Geiger et al., CVPR 2012).
//
// Layout: `path` is a sequence folder holding velodyne/*.bin, or a folder of
// the .bin files themselves. Files are taken in file-name order; a name made
// of digits (000080.bin) is the scan's frame number, otherwise the frame is
// the position in the folder. Optional, looked up in `path`: calib.txt (its
// `Tr:` line is T_cam0_velo, 3x4 row-major) and times.txt (one stamp in
// seconds per line).
//
// Payload (sensor `sensor`, default "lidar"): core::PointCloud, Velodyne frame
// (x forward, y left, z up), metres, intensity = reflectance; read lazily
// (registration::readKittiBin) when an element's raw data is loaded.
//
// Stamps: from times.txt, line i for file i when it has exactly one line per
// file, else line `frame` (a full sequence's times.txt); without times.txt,
// frame * 0.1 s (the 10 Hz sensor). Stamps must increase strictly.
//
// Ground truth (optional `ground_truth`: a KITTI poses file, 12 numbers per
// line = T_world_cam0 3x4 row-major, in the first cam0 frame; relative paths
// are relative to `path`): line first_frame + i is file i (`first_frame`
// defaults to the first file's frame number). The Velodyne trajectory is
// T_velo0_velo_i = Tr^-1 * GT_i * Tr (Tr from calib.txt; identity, with a
// warning, without one). It is kept in memory (groundTruth()) and written
// as a TUM file to a cache folder (`ground_truth_dir`, default
// <system temp>/omnimapper_kitti_velodyne/<hash of the inputs>/), whose path
// groundTruthPath() returns, so `run`/`compare` evaluate against it.
//
// Errors (core::Result, naming the file and line): no .bin files, a .bin
// whose size is not a multiple of 16 (checked at open from the size only),
// malformed calib/times/poses lines, too few times or poses lines,
// non-increasing stamps.
//
// Threads: next() from one thread; load() only reads the immutable file list
// and may be called concurrently.
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/plugin/plugin_registry.h"

namespace omnimapper::plugins {

struct KittiVelodyneOptions {
  std::filesystem::path folder;
  std::string sensor = "lidar";  ///< non-empty
  /// KITTI poses file (cam0 frame); empty: no ground truth.
  std::filesystem::path ground_truth;
  /// Line (0-based) of the poses file for the first scan; < 0: the first
  /// file's frame number (0 when its name is not a number).
  long first_frame = -1;
  /// Where the TUM ground truth is written; empty: the temp cache folder.
  std::filesystem::path ground_truth_dir;

  core::Status validate() const;
};

class KittiVelodyneReader : public core::DatasetReader {
 public:
  static core::Result<std::unique_ptr<KittiVelodyneReader>> open(
      const KittiVelodyneOptions& options);

  std::vector<std::string> sensors() const override { return {options_.sensor}; }
  std::size_t numElements() const { return files_.size(); }
  core::TimeRange timeSpan() const;
  std::optional<core::DatasetExtent> extent() const override {
    return core::DatasetExtent{numElements(), timeSpan()};
  }
  /// The TUM file written at open() when a ground truth was given.
  std::optional<std::filesystem::path> groundTruthPath() const override;

  /// T_velo0_velo per scan (empty without ground truth).
  /// The Velodyne ground truth (empty without a `ground_truth` file).
  const core::Trajectory& groundTruthTrajectory() const { return ground_truth_; }
  std::optional<core::Trajectory> groundTruth() const override {
    if (ground_truth_.empty()) return std::nullopt;
    return ground_truth_;
  }
  /// T_cam0_velo from calib.txt (identity without one).
  const core::Pose3& T_cam0_velo() const { return T_cam0_velo_; }
  bool hasCalibration() const { return has_calib_; }
  std::vector<std::filesystem::path> files() const;

 protected:
  core::Result<std::optional<core::Element>> readNext() override;
  core::Result<std::optional<core::Element>> readNext(const std::string& sensor) override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct File {
    std::filesystem::path path;
    long frame = 0;
    core::Timestamp stamp;
  };
  KittiVelodyneReader() = default;
  core::Element makeElement(std::size_t i) const;
  // The steps of open(), in order; each error names the file at fault.
  core::Status listScans(const std::filesystem::path& folder);
  core::Status readCalibration(const std::filesystem::path& calib);
  core::Status assignStamps(const std::filesystem::path& times_path);
  core::Status loadGroundTruth(const std::filesystem::path& folder,
                               const std::filesystem::path& calib);

  KittiVelodyneOptions options_;
  std::vector<File> files_;
  core::Pose3 T_cam0_velo_;
  bool has_calib_ = false;
  core::Trajectory ground_truth_;
  std::filesystem::path ground_truth_path_;
  std::size_t cursor_ = 0, sensor_cursor_ = 0;
};

/// Registers "kitti_velodyne" as a dataset reader. Parameters
/// (docs/plugins/kitti_velodyne.md): path (required), error_policy (accepted
/// for uniformity; stamps must increase), sensor, ground_truth, first_frame,
/// ground_truth_dir.
core::Status registerKittiVelodyneReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
