// "seven_scenes": a DatasetReader over one sequence folder of Microsoft's
// 7-Scenes RGB-D dataset (Shotton et al., CVPR 2013), e.g. seq-01/ or
// tsdf-fusion's data/ folder:
//   frame-NNNNNN.color.png | .color.jpg  8-bit colour, 640x480
//   frame-NNNNNN.depth.png               16-bit depth, millimetres; 0 and 65535 = no depth
//   frame-NNNNNN.pose.txt                4x4 row-major T_world_camera (camera-to-world)
//   camera-intrinsics.txt                optional 3x3 camera matrix
// A folder without frame files but with a data/ sub-folder that has them is
// read from there. Frames are ordered by NNNNNN and stamped NNNNNN / rate_hz
// (7-Scenes has no stamps). Intrinsics: fx, fy, cx, cy from the config, else
// camera-intrinsics.txt, else 585, 585, 320, 240 (the values 7-Scenes
// publishes). The colour camera of 7-Scenes is not registered to the depth
// camera (docs/plugins/seven_scenes.md), so colour-depth alignment is
// approximate.
//
// Elements, payload, laziness and threads: RgbdImageFolderReader. The pose
// files are parsed at open (groundTruth()); a missing or malformed one is an
// error naming it, or with missing_pose: skip a missing one is left out of
// the ground truth.
#pragma once

#include <memory>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/plugins/rgbd_image_folder.h"

namespace omnimapper::plugins {

/// 7-Scenes' published depth intrinsics (640 x 480).
core::CameraIntrinsics sevenScenesDefaultIntrinsics();

/// Scans `params.folder`. Errors: no folder, no frame-*.depth.png, a depth
/// image without a colour image, an unreadable camera-intrinsics.txt, a
/// missing (policy error) or malformed pose file -- each naming the file.
core::Result<std::unique_ptr<RgbdImageFolderReader>> openSevenScenes(
    const RgbdFolderParams& params);

/// Registers "seven_scenes". Parameters (docs/plugins/seven_scenes.md): path
/// (required), fx, fy, cx, cy, width, height, depth_scale, rate_hz,
/// missing_pose; error_policy is accepted and unused.
core::Status registerSevenScenesReader(core::PluginRegistry& registry);

}  // namespace omnimapper::plugins
