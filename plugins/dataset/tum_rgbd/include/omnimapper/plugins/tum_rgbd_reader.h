// TumRgbdReader ("tum_rgbd"): a DatasetReader over one sequence folder of the
// TUM RGB-D benchmark (Sturm et al., IROS 2012), e.g. rgbd_dataset_freiburg1_xyz/:
//   rgb.txt            "timestamp filename" per line, '#' comments (rgb/<t>.png)
//   depth.txt          the same for depth/<t>.png
//   rgb/*.png          8-bit colour (grey and 4-channel PNGs are converted to RGB)
//   depth/*.png        16-bit depth, value / depth_factor = metres, 0 = no depth
//   accelerometer.txt  optional, "t ax ay az" (m/s^2)
//   groundtruth.txt    optional, TUM trajectory "t tx ty tz qx qy qz qw"
// Stamps are seconds, parsed exactly to the nanosecond.
//
// Sensors and payloads (docs/plugins/tum_rgbd.md):
//   "rgbd"           core::RgbdFrame, one per associated colour/depth pair. The
//                    element stamp is the depth image's; color_stamp the colour
//                    image's. depth is kDepth32f in metres, NaN where the PNG
//                    holds 0; color is kRgb8; intrinsics as configured, with the
//                    image size. With `cloud` the organised cloud back-projected
//                    from depth (camera frame: x right, y down, z forward,
//                    metres; NaN points where there is no depth; coloured),
//                    every cloud_stride-th pixel in u and v.
//   "accelerometer"  core::ImuSample with linear_acceleration only (m/s^2, the
//                    sensor frame of the file; includes gravity). Present only
//                    when accelerometer.txt exists.
// Elements of both sensors are merged in time order (equal stamps:
// "accelerometer" first); ids are the merged position, so next() and
// next(sensor) give an element the same id.
//
// Association: as TUM's associate.py. Every (colour, depth) pair whose stamps
// differ by less than max_time_gap is a candidate; candidates are taken in
// order of increasing difference (ties: earlier depth, then earlier colour),
// each image at most once. Images left without a partner are counted in
// stats(), not delivered.
//
// Laziness: opening reads and checks the three text files and keeps the
// file names and the accelerometer samples (32 bytes each); images are read
// only when an element's raw data is handed out (eager) or on load().
//
// Errors name "<file>:<line>: what was expected": a missing folder, rgb.txt or
// depth.txt, malformed lines, and unsorted or duplicate stamps (policy below)
// at open; a missing or unreadable image, a depth PNG that is not 16-bit
// single-channel, a colour PNG that is not 8-bit, colour and depth of
// different sizes, or images of another size than the built-in intrinsics, at
// load time (naming the image and its list line). io::OrderPolicy decides for
// the text files:
//   fail     (default) a malformed line, an unsorted or a duplicate stamp is an error;
//   skip     malformed lines and lines not after the previous kept stamp are dropped;
//   reorder  malformed lines are dropped, lines sorted by stamp, later duplicates dropped.
// Dropped lines are counted in stats() and logged once per file.
//
// Threads: next() and setOptions() from one thread (the run loop). load() only
// reads the immutable index and image files, so plugin workers may call it
// concurrently with each other and with next().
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
#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/order_policy.h"
#include "omnimapper/io/trajectory_file.h"

namespace omnimapper::plugins {

/// The published intrinsics of TUM's three Kinects (640 x 480, pixels;
/// https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats).
enum class TumCamera { kFreiburg1, kFreiburg2, kFreiburg3 };
/// "freiburg1" | "freiburg2" | "freiburg3" (also "fr1", "fr2", "fr3").
core::Result<TumCamera> parseTumCamera(const std::string& name);
const char* tumCameraName(TumCamera camera);
core::CameraIntrinsics tumIntrinsics(TumCamera camera);
/// The camera named in a TUM folder name ("rgbd_dataset_freiburg2_desk" ->
/// kFreiburg2); nullopt when the name holds none of freiburg1/2/3.
std::optional<TumCamera> tumCameraFromFolderName(const std::string& folder_name);

struct TumRgbdOptions {
  /// The sequence folder (holding rgb.txt and depth.txt).
  std::filesystem::path folder;
  io::OrderPolicy error_policy = io::OrderPolicy::kFail;
  /// Largest stamp difference of an associated pair, seconds, > 0 (exclusive).
  double max_time_gap = 0.02;
  /// Built-in intrinsics; unset: detected from the folder name. Ignored when
  /// `intrinsics` is set.
  std::optional<TumCamera> camera;
  /// Explicit intrinsics (fx, fy > 0); width/height 0 take the image size.
  std::optional<core::CameraIntrinsics> intrinsics;
  /// Depth PNG value per metre (> 0); TUM's is 5000.
  double depth_factor = 5000.0;
  /// Also back-project the organised cloud into RgbdFrame::cloud.
  bool cloud = false;
  /// Cloud: every cloud_stride-th pixel in u and v (>= 1).
  std::uint32_t cloud_stride = 1;

  core::Status validate() const;
};

/// The drop counts (io::RecordDropCounts) and what this reader adds.
struct TumRgbdStats : io::RecordDropCounts {
  std::size_t pairs = 0;            ///< associated colour/depth pairs (rgbd elements)
  std::size_t unmatched_rgb = 0;    ///< colour images without a depth partner
  std::size_t unmatched_depth = 0;  ///< depth images without a colour partner
  std::size_t accelerometer = 0;    ///< accelerometer samples kept
};

class TumRgbdReader : public core::DatasetReader {
 public:
  /// Reads and checks rgb.txt, depth.txt and accelerometer.txt and
  /// associates the images. Error for invalid options, a missing folder or
  /// list file, a camera that can be neither detected nor is given, or (policy
  /// fail) the first bad line, naming file and line.
  static core::Result<std::unique_ptr<TumRgbdReader>> open(const TumRgbdOptions& options);

  /// {"accelerometer", "rgbd"}, or {"rgbd"} without accelerometer.txt.
  std::vector<std::string> sensors() const override;

  const TumRgbdStats& stats() const { return stats_; }
  /// The intrinsics every frame carries (width/height 0 when taken from the images).
  const core::CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// <folder>/groundtruth.txt when it exists (a TUM trajectory of T_world_camera,
  /// readable with io::readTrajectory), else nullopt. The reader does not parse it.
  std::optional<std::filesystem::path> groundTruthPath() const override {
    if (ground_truth_.empty()) return std::nullopt;
    return ground_truth_;
  }

 protected:
  core::Element indexedElement(const core::StreamIndex::Entry& entry) const override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  struct ListEntry {  ///< one line of rgb.txt / depth.txt
    core::Timestamp stamp;
    std::string file;  ///< as written, relative to the folder
    std::uint64_t line = 0;
  };
  struct Pair {
    ListEntry rgb;
    ListEntry depth;
  };
  struct AccelSample {
    core::Timestamp stamp;
    std::uint64_t line = 0;
    float a[3] = {0.0f, 0.0f, 0.0f};
  };

  TumRgbdReader() = default;
  core::Result<std::shared_ptr<const core::RawData>> loadFrame(const Pair& pair) const;

  TumRgbdOptions options_;
  core::CameraIntrinsics intrinsics_;
  bool builtin_intrinsics_ = false;
  std::filesystem::path ground_truth_;
  std::vector<Pair> pairs_;  ///< by depth stamp
  std::vector<AccelSample> accel_;
  bool has_accel_ = false;
  TumRgbdStats stats_;
};

/// Registers "tum_rgbd" as a dataset reader. Parameters (docs/plugins/tum_rgbd.md):
/// path (required), error_policy, max_time_gap, camera, fx, fy, cx, cy,
/// depth_factor, cloud, cloud_stride. Error when already registered.
core::Status registerTumRgbdReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
