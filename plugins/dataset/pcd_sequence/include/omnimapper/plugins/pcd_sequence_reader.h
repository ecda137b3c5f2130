// PcdSequenceReader ("pcd_sequence"): a DatasetReader over a folder of PCD
// files (one cloud per file: a lidar sweep, a depth-camera frame), with an
// optional pose log.
//
// Files: every *.pcd in the folder (not recursive), ASCII, binary or
// binary_compressed (LZF), any field set; read with PCL's PCDReader. Files are
// taken in sorted file-name order (byte order: zero-pad numbers or use
// error_policy: reorder).
//
// Payload (sensor `sensor`, default "lidar"): core::PointCloud in the sensor
// frame, metres. x, y, z are required; intensity (any numeric type) and the
// colour (field rgb or rgba, packed 0x00RRGGBB) are copied when present. An
// organised file (height > 1) stays organised (width x height, row-major, its
// NaN points kept).
//
// Timestamps (stamp_source, default auto = the first that applies):
//   poses  the pose log's stamps, line i for file i (pose_match: order);
//   names  parsed from the file name (stem): seconds "1234.567", "1316614"
//          (optionally after a letters/underscore prefix: "scan_12.5"), a
//          19-digit integer as nanoseconds "1316614000123456789", or a PCL
//          grabber name "frame_20121214T142255.814212" (UTC date and time);
//   rate   file i at i / rate seconds (rate in Hz, > 0).
// Under auto, names are used only when every file name parses, and the rate
// only when it is given; otherwise opening fails naming the first file whose
// name holds no stamp.
//
// Pose log (`poses`, optional; a path relative to the folder unless
// absolute): TUM lines "t x y z qx qy qz qw" (seconds, metres, unit
// quaternion; '#' comments), read with io::readTrajectory. Its poses are
// elements of a second sensor (`pose_sensor`, default "pose") with an
// io::NumericRecord of columns x, y, z, qx, qy, qz, qw: exactly the 3D pose
// columns the "odometry" pose plugin reads, so it can use them as an odometry
// source. pose_match decides how the log relates to the files:
//   order  (default) one line per file in file order: the counts must match,
//          and file i takes line i's stamp (when stamps come from the poses);
//   stamp  the lines stand on their own stamps; file stamps come from names or
//          the rate. Files without a pose within max_pose_gap are counted.
//
// Elements of both sensors are merged in time order (equal stamps: the cloud
// first); ids are the merged position, the same for next() and next(sensor).
//
// Laziness: opening lists the files and reads each PCD header (not the data)
// to check it early; the points are read when an element's raw data is
// handed out (eager) or on load().
//
// Errors (core::Result, naming the file): an empty folder, a PCD whose header
// PCL cannot read (with PCL's reason), a cloud without x/y/z, a pose log
// line count that does not match, malformed pose lines ("<file>:<line>: ..."),
// and non-monotonic stamps. io::OrderPolicy decides for stamps (from names or
// the log) that do not increase in file order:
//   fail     (default) an error naming both files;
//   skip     files not after the previous kept stamp are dropped;
//   reorder  files are sorted by stamp (stable), later duplicates dropped.
// Dropped files are counted in stats() and logged once.
//
// Threads: next() from one thread (the run loop). load() reads only the
// immutable file list, so plugin workers may call it concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins {

/// The stamp a PCD file name encodes (see the file comment: seconds,
/// 19-digit nanoseconds, PCL grabber "frame_YYYYMMDDTHHMMSS.ffffff" in UTC);
/// nullopt when the stem is none of these. `stem` is the name without ".pcd".
std::optional<core::Timestamp> stampFromPcdName(const std::string& stem);

struct PcdSequenceOptions {
  enum class StampSource { kAuto, kPoses, kNames, kRate };
  enum class PoseMatch { kOrder, kStamp };

  std::filesystem::path folder;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  /// Sensor id of the clouds (non-empty).
  std::string sensor = "lidar";
  /// Optional TUM pose log; relative paths are relative to `folder`.
  std::filesystem::path poses;
  /// Sensor id of the pose log's elements (non-empty, not `sensor`).
  std::string pose_sensor = "pose";
  PoseMatch pose_match = PoseMatch::kOrder;
  /// pose_match stamp: a file counts as matched when a pose is this close, s (> 0).
  double max_pose_gap = 0.05;
  StampSource stamp_source = StampSource::kAuto;
  /// Files per second for stamps from the order (Hz); 0: not given. >= 0.
  double rate = 0.0;

  core::Status validate() const;
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct PcdSequenceStats : io::RecordDropCounts {
  std::size_t files = 0;               ///< clouds delivered
  std::size_t poses = 0;               ///< pose records delivered
  std::size_t files_without_pose = 0;  ///< pose_match stamp: no pose within max_pose_gap
  /// Where the file stamps came from: "poses", "names" or "rate".
  std::string stamp_source;
};

class PcdSequenceReader : public core::DatasetReader {
 public:
  /// Lists the files, reads their headers and the pose log, and settles the
  /// stamps. Errors as in the file comment.
  static core::Result<std::unique_ptr<PcdSequenceReader>> open(const PcdSequenceOptions& options);

  /// {sensor} or, with a pose log, {sensor, pose_sensor}.
  std::vector<std::string> sensors() const override;

  const PcdSequenceStats& stats() const { return stats_; }
  /// The pose log as read (empty without one).
  const core::Trajectory& poses() const { return poses_; }
  /// The files in delivery order, with their stamps.
  std::vector<std::filesystem::path> files() const;

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct File {
    std::filesystem::path path;
    core::Timestamp stamp;
  };

  PcdSequenceReader() = default;
  /// Reads options_.poses (when given) into poses_.
  core::Status readPoseLog();
  /// Sets files_[i].stamp and stats_.stamp_source.
  core::Status settleStamps();

  PcdSequenceOptions options_;
  std::vector<File> files_;
  core::Trajectory poses_;
  std::filesystem::path pose_path_;
  io::NumericRecord::Columns pose_columns_;
  PcdSequenceStats stats_;
};

/// Reads one PCD file into a PointCloud (any PCD encoding; x, y, z required).
/// The error names the file and gives PCL's reason.
core::Result<std::shared_ptr<const core::PointCloud>> readPcdFile(
    const std::filesystem::path& path);

/// Registers "pcd_sequence" as a dataset reader. Parameters
/// (docs/plugins/pcd_sequence.md): path (required), error_policy, sensor,
/// poses, pose_sensor, pose_match, max_pose_gap, stamp_source, rate. Error
/// when already registered.
core::Status registerPcdSequenceReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
