// RgbdImageFolderReader: the DatasetReader shared by the readers of RGB-D
// datasets stored as one image file per frame and no stamps -- "seven_scenes"
// (Microsoft 7-Scenes) and "redwood" (ICL-NUIM / Augmented ICL-NUIM /
// Redwood). Each format's reader scans its folder into a list of
// RgbdFolderFrame and hands it here; this class serves the elements, decodes
// the images lazily and exposes the reference trajectory.
//
// Sensor "rgbd", payload core::RgbdFrame: depth kDepth32f in metres (PNG value
// / depth_scale; 0 and 65535 -- Kinect's "no reading" -- become NaN), colour
// kRgb8 (JPEG or PNG, grey and 4-channel converted), the configured intrinsics
// with the image size, color_stamp = the element stamp (one stamp per frame).
//
// Laziness: opening only lists files (and parses the pose files); images are
// decoded when an element's raw data is handed out (eager) or on load().
//
// Errors name the file and say what was expected: an image that is missing or
// cannot be decoded, a depth image that is not 16-bit single-channel, a colour
// or depth image of another size than `width` x `height`. A depth image
// without any valid pixel is not an error here (it is valid data); consumers
// see an all-NaN depth (rgbd_odometry counts a failed alignment).
//
// Threads: next() from one thread; load() only reads the immutable frame list
// and image files, so workers may call it concurrently.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/dataset_reader.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/core/plugin/parameter_map.h"

namespace omnimapper::plugins {

/// One frame on disk: paths relative to the reader's folder.
struct RgbdFolderFrame {
  std::string color;
  std::string depth;
  core::Timestamp stamp;
  /// The dataset's reference pose T_world_camera of this frame, if any.
  std::optional<core::Pose3> T_world_camera;
};

struct RgbdFolderOptions {
  /// Reader type, the prefix of every message ("seven_scenes: ...").
  std::string type;
  std::filesystem::path folder;
  /// fx, fy, cx, cy in pixels; width/height = the image size every frame must have.
  core::CameraIntrinsics intrinsics;
  /// Depth PNG value per metre (> 0); 1000 = millimetres.
  double depth_scale = 1000.0;
};

/// Reads a 3x3 camera matrix "fx 0 cx / 0 fy cy / 0 0 1" (7-Scenes'
/// camera-intrinsics.txt; whitespace separated, 9 finite numbers) into `k`'s
/// fx, fy, cx, cy. Error naming the file when it cannot be read or is not that.
core::Status readCameraMatrixFile(const std::filesystem::path& path, core::CameraIntrinsics* k);

/// Reads a row-major 4x4 homogeneous matrix (16 finite numbers, last row
/// 0 0 0 1 within 1e-6) from `text`; `where` prefixes the error.
core::Result<core::Pose3> parsePoseMatrix(const std::vector<double>& values,
                                          const std::string& where);

class RgbdImageFolderReader : public core::DatasetReader {
 public:
  /// `frames` must be non-empty with strictly increasing stamps.
  static core::Result<std::unique_ptr<RgbdImageFolderReader>> create(
      const RgbdFolderOptions& options, std::vector<RgbdFolderFrame> frames);

  std::vector<std::string> sensors() const override { return {"rgbd"}; }
  std::size_t numElements() const { return frames_.size(); }
  core::TimeRange timeSpan() const;
  std::optional<core::DatasetExtent> extent() const override {
    return core::DatasetExtent{numElements(), timeSpan()};
  }
  const core::CameraIntrinsics& intrinsics() const { return options_.intrinsics; }
  const std::vector<RgbdFolderFrame>& frames() const { return frames_; }
  /// The frames' reference poses (dataset world frame, T_world_camera) at the
  /// element stamps; frames without a pose are left out; nullopt when none has one.
  std::optional<core::Trajectory> groundTruth() const override;

 protected:
  core::Result<std::optional<core::Element>> readNext() override;
  core::Result<std::optional<core::Element>> readNext(const std::string& sensor) override;
  core::Result<std::shared_ptr<const core::RawData>> loadRaw(const core::Element& element) override;

 private:
  RgbdImageFolderReader() = default;
  core::Element makeElement(std::size_t index) const;
  core::Result<std::shared_ptr<const core::RawData>> loadFrame(const RgbdFolderFrame& f) const;

  RgbdFolderOptions options_;
  std::vector<RgbdFolderFrame> frames_;
  std::size_t cursor_ = 0, sensor_cursor_ = 0;
};

/// The options both image-folder readers take (docs/plugins/seven_scenes.md,
/// docs/plugins/redwood.md).
struct RgbdFolderParams {
  std::filesystem::path folder;  ///< `path`
  /// fx, fy, cx, cy given in the config (all four or none).
  std::optional<core::CameraIntrinsics> intrinsics;
  std::uint32_t width = 640, height = 480;  ///< expected image size, pixels
  double depth_scale = 1000.0;              ///< PNG value per metre
  double rate_hz = 30.0;                    ///< nominal frame rate of the stamps
  /// A frame without a reference pose: error (default) or skip (the frame is
  /// still delivered; the ground truth leaves it out, with one warning).
  bool skip_missing_pose = false;
};
/// Parses `path`, fx, fy, cx, cy, width, height, depth_scale, rate_hz and
/// missing_pose (error | skip) into `out`; `extra_keys` are the reader's own
/// keys, accepted by the unknown-key check. Errors name the key.
core::Status readRgbdFolderParams(const core::ParameterMap& p,
                                  const std::vector<std::string>& extra_keys,
                                  RgbdFolderParams* out);

/// The reader options for `folder`: intrinsics from `params`, else
/// <folder>/camera-intrinsics.txt when it exists, else `defaults`; the size
/// and depth scale from `params`. Error naming a malformed camera file.
core::Result<RgbdFolderOptions> folderOptions(const std::string& type,
                                              const std::filesystem::path& folder,
                                              const RgbdFolderParams& params,
                                              const core::CameraIntrinsics& defaults);

/// Stamps of frame i = i / rate_hz seconds (nanosecond rounding); rate > 0.
core::Timestamp nominalStamp(std::size_t index, double rate_hz);

}  // namespace omnimapper::plugins
