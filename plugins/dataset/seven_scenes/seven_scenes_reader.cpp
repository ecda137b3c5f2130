#include "omnimapper/plugins/seven_scenes_reader.h"

#include <algorithm>
#include <fstream>
#include <map>

#include "dataset_folder.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "text_numbers.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr const char* kType = "seven_scenes";

// frame-NNNNNN.depth.png -> NNNNNN; false for other names.
bool frameNumber(const std::string& name, std::int64_t* n) {
  const std::string prefix = "frame-", suffix = ".depth.png";
  if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
      name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return false;
  }
  const std::string digits =
      name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
  return detail::parseInt64(digits, n) && *n >= 0;
}

std::map<std::int64_t, std::string> depthFiles(const fs::path& folder) {
  std::map<std::int64_t, std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    std::int64_t n = 0;
    const std::string name = it->path().filename().string();
    if (frameNumber(name, &n)) out.emplace(n, name);
  }
  return out;
}

Result<core::Pose3> readPoseFile(const fs::path& path) {
  std::ifstream in(path);
  if (!in)
    return Status::Error(std::string(kType) + ": cannot open pose file '" + path.string() + "'");
  std::vector<double> v;
  for (std::string token; in >> token;) {
    double x = 0.0;
    if (!detail::parseDouble(token, &x)) {
      return Status::Error(std::string(kType) + ": pose file '" + path.string() + "': '" + token +
                           "' is not a finite number");
    }
    v.push_back(x);
  }
  return parsePoseMatrix(v, std::string(kType) + ": pose file '" + path.string() + "': ");
}

}  // namespace

core::CameraIntrinsics sevenScenesDefaultIntrinsics() {
  return {585.0, 585.0, 320.0, 240.0, 640, 480};  // fx, fy, cx, cy, width, height
}

Result<std::unique_ptr<RgbdImageFolderReader>> openSevenScenes(const RgbdFolderParams& params) {
  std::error_code ec;
  fs::path folder = params.folder;
  if (Status s = detail::checkDatasetFolder(kType, "dataset", folder); !s) return s;
  auto depths = depthFiles(folder);
  if (depths.empty() && fs::is_directory(folder / "data", ec)) {
    folder /= "data";
    depths = depthFiles(folder);
  }
  if (depths.empty()) {
    return Status::Error(std::string(kType) + ": no frame-NNNNNN.depth.png in '" +
                         params.folder.string() + "' (expected a 7-Scenes sequence folder)");
  }
  auto o = folderOptions(kType, folder, params, sevenScenesDefaultIntrinsics());
  if (!o.ok()) return o.status();

  std::vector<RgbdFolderFrame> frames;
  std::size_t missing_poses = 0;
  std::string first_missing;
  for (const auto& [n, depth] : depths) {
    const std::string stem = depth.substr(0, depth.size() - std::string(".depth.png").size());
    RgbdFolderFrame f;
    f.depth = depth;
    for (const char* ext : {".color.png", ".color.jpg"}) {
      if (fs::is_regular_file(folder / (stem + ext), ec)) {
        f.color = stem + ext;
        break;
      }
    }
    if (f.color.empty()) {
      return Status::Error(std::string(kType) + ": '" + (folder / depth).string() +
                           "' has no colour image (" + stem + ".color.png or .color.jpg)");
    }
    f.stamp = nominalStamp(static_cast<std::size_t>(n), params.rate_hz);
    const fs::path pose = folder / (stem + ".pose.txt");
    if (fs::exists(pose, ec)) {
      auto T = readPoseFile(pose);
      if (!T.ok()) return T.status();
      f.T_world_camera = *T;
    } else if (!params.skip_missing_pose) {
      return Status::Error(std::string(kType) + ": pose file '" + pose.string() +
                           "' does not exist (set missing_pose: skip to run without it)");
    } else if (missing_poses++ == 0) {
      first_missing = pose.string();
    }
    frames.push_back(std::move(f));
  }
  if (missing_poses > 0) {
    detail::logger("plugin.seven_scenes")
        ->warn(
            "seven_scenes: {} frames have no pose file (first: '{}'); the ground truth "
            "leaves them out",
            missing_poses, first_missing);
  }
  return RgbdImageFolderReader::create(*o, std::move(frames));
}

Status registerSevenScenesReader(core::PluginRegistry& registry) {
  auto params = [](const core::ParameterMap& p) -> Result<RgbdFolderParams> {
    RgbdFolderParams params;
    if (Status s = readRgbdFolderParams(p, {}, &params); !s) return s;
    return params;
  };
  return registry.registerDatasetReader(kType, detail::readerFactory(params, &openSevenScenes));
}

}  // namespace omnimapper::plugins
