// "redwood": a DatasetReader over an RGB-D folder in the layout of Redwood
// (Choi et al., CVPR 2015), ICL-NUIM and Augmented ICL-NUIM, as Open3D's
// reconstruction system reads them:
//   image/NNNNN.jpg | .png   8-bit colour
//   depth/NNNNN.png          16-bit depth, millimetres (depth_scale); 0 = no depth
//   a trajectory (optional): a Redwood/Open3D ".log" -- per frame a line
//     "i j k" (i = frame number) then 4 lines of the row-major 4x4
//     T_world_camera -- or a TUM file "t tx ty tz qx qy qz qw" with one pose
//     per frame in frame order, whose stamps then become the frame stamps.
//   camera-intrinsics.txt    optional 3x3 camera matrix
// Frames are image/depth pairs with the same number NNNNN, ordered by it and
// stamped NNNNN / rate_hz unless a TUM trajectory gives stamps.
//
// The trajectory file: `trajectory` (relative to the folder, or absolute);
// unset: the folder's one "*-traj.txt" (Augmented ICL-NUIM's ground-truth
// name), else its one "*.log"; none: no ground truth; several candidates:
// an error asking for `trajectory`. The .log/TUM layout is told from the
// first line (3 integers: .log; 8 numbers: TUM). Intrinsics: fx, fy, cx, cy
// from the config, else camera-intrinsics.txt, else ICL-NUIM's 525, 525,
// 319.5, 239.5.
//
// Elements, payload, laziness and threads: RgbdImageFolderReader. Errors
// name the file (and line): no image/ or depth/, a depth image without its
// colour image, a malformed trajectory, a frame the trajectory has no pose
// for (missing_pose: error; skip leaves it out of the ground truth).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/rgbd_image_folder.h"

namespace omnimapper::plugins {

/// ICL-NUIM's intrinsics (640 x 480), also Redwood's default.
core::CameraIntrinsics iclNuimDefaultIntrinsics();

/// Frame number -> T_world_camera of a Redwood/Open3D .log file. Errors name
/// file:line (a header that is not 3 integers, a short or malformed matrix,
/// a repeated frame number).
core::Result<std::map<std::int64_t, core::Pose3>> readRedwoodLog(const std::filesystem::path& path);

/// Scans `params.folder` with the trajectory file `trajectory` ("" = auto,
/// "none" = no ground truth).
core::Result<std::unique_ptr<RgbdImageFolderReader>> openRedwood(const RgbdFolderParams& params,
                                                                 const std::string& trajectory);

/// Registers "redwood". Parameters (docs/plugins/redwood.md): path (required),
/// trajectory, fx, fy, cx, cy, width, height, depth_scale, rate_hz,
/// missing_pose; error_policy is accepted and unused.
core::Status registerRedwoodReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
