#include "omnimapper/plugins/redwood_reader.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "dataset_folder.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "text_numbers.h"

namespace omnimapper::plugins {

namespace fs = std::filesystem;

namespace {

constexpr const char* kType = "redwood";

std::string prefix(const fs::path& file, std::uint64_t line) {
  return std::string(kType) + ": " + detail::where(file, line);
}

// NNNNN.<ext> files of `dir` whose extension is one of `exts`, by number.
std::map<std::int64_t, std::string> numberedFiles(const fs::path& dir,
                                                  const std::vector<std::string>& exts) {
  std::map<std::int64_t, std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const fs::path& p = it->path();
    std::int64_t n = 0;
    if (std::find(exts.begin(), exts.end(), p.extension().string()) == exts.end()) continue;
    if (!detail::parseInt64(p.stem().string(), &n) || n < 0) continue;
    out.emplace(n, p.filename().string());  // .png and .jpg of one number: the first listed
  }
  return out;
}

std::vector<std::string> fields(const std::string& text) {
  std::istringstream ss(text);
  std::vector<std::string> out;
  for (std::string f; ss >> f;) out.push_back(f);
  return out;
}

// The first non-blank, non-'#' line's field count, 0 when there is none.
std::size_t firstLineFields(const fs::path& path) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    auto f = fields(line);
    if (!f.empty() && f[0][0] != '#') return f.size();
  }
  return 0;
}

Result<fs::path> findTrajectory(const fs::path& folder, const std::string& option) {
  if (option == "none") return fs::path();
  std::error_code ec;
  if (!option.empty()) {
    fs::path p = fs::path(option).is_absolute() ? fs::path(option) : folder / option;
    if (!fs::is_regular_file(p, ec)) {
      return Status::Error(std::string(kType) + ": trajectory file '" + p.string() +
                           "' does not exist");
    }
    return p;
  }
  std::vector<fs::path> traj, log;
  for (fs::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const auto ends = [&](const std::string& s) {
      return name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    if (ends("-traj.txt")) traj.push_back(it->path());
    if (ends(".log")) log.push_back(it->path());
  }
  for (const auto* candidates : {&traj, &log}) {
    if (candidates->size() == 1) return candidates->front();
    if (candidates->size() > 1) {
      return Status::Error(std::string(kType) + ": several trajectory files in '" +
                           folder.string() + "' ('" + (*candidates)[0].filename().string() +
                           "', '" + (*candidates)[1].filename().string() +
                           "', ...); choose one with trajectory: <file> (or none)");
    }
  }
  return fs::path();
}

}  // namespace

core::CameraIntrinsics iclNuimDefaultIntrinsics() {
  return {525.0, 525.0, 319.5, 239.5, 640, 480};  // fx, fy, cx, cy, width, height
}

Result<std::map<std::int64_t, core::Pose3>> readRedwoodLog(const fs::path& path) {
  std::ifstream in(path);
  if (!in) return Status::Error(std::string(kType) + ": cannot open '" + path.string() + "'");
  std::map<std::int64_t, core::Pose3> out;
  std::uint64_t line_no = 0;
  std::string text;
  const auto next = [&](std::vector<std::string>* f) {
    while (std::getline(in, text)) {
      ++line_no;
      *f = fields(text);
      if (!f->empty()) return true;
    }
    return false;
  };
  std::vector<std::string> f;
  while (next(&f)) {
    const std::uint64_t header = line_no;
    std::int64_t id[3];
    if (f.size() != 3 || !detail::parseInt64(f[0], &id[0]) || !detail::parseInt64(f[1], &id[1]) ||
        !detail::parseInt64(f[2], &id[2])) {
      return Status::Error(
          prefix(path, header) +
          "expected a .log header 'i j k' (3 integers, i = frame number), found '" + text + "'");
    }
    std::vector<double> m;
    for (int r = 0; r < 4; ++r) {
      if (!next(&f)) {
        return Status::Error(prefix(path, line_no) + "the matrix of frame " +
                             std::to_string(id[0]) + " ends after " + std::to_string(r) +
                             " of 4 rows");
      }
      for (const std::string& s : f) {
        double v = 0.0;
        if (f.size() != 4 || !detail::parseDouble(s, &v)) {
          return Status::Error(prefix(path, line_no) +
                               "expected a matrix row of 4 finite numbers, found '" + text + "'");
        }
        m.push_back(v);
      }
    }
    auto T = parsePoseMatrix(m, prefix(path, header));
    if (!T.ok()) return T.status();
    if (!out.emplace(id[0], *T).second) {
      return Status::Error(prefix(path, header) + "frame " + std::to_string(id[0]) +
                           " appears twice");
    }
  }
  return out;
}

namespace {

// Poses from a Redwood .log (by frame number; a missing one is an error
// unless skip_missing_pose, then counted in *missing).
Status applyRedwoodLog(const fs::path& path, const std::vector<std::int64_t>& numbers,
                       bool skip_missing_pose, std::vector<RgbdFolderFrame>* frames,
                       std::size_t* missing) {
  auto log = readRedwoodLog(path);
  if (!log.ok()) return log.status();
  for (std::size_t i = 0; i < frames->size(); ++i) {
    RgbdFolderFrame& frame = (*frames)[i];
    auto it = log->find(numbers[i]);
    if (it != log->end()) {
      frame.T_world_camera = it->second;
    } else if (!skip_missing_pose) {
      return Status::Error(std::string(kType) + ": '" + path.string() + "' has no pose for frame " +
                           std::to_string(numbers[i]) + " ('" + frame.depth +
                           "'; set missing_pose: skip to run without it)");
    } else {
      ++*missing;
    }
  }
  return Status::Ok();
}

// Stamps and poses from a TUM trajectory, one line per frame in frame order.
Status applyTumTrajectory(const fs::path& path, std::vector<RgbdFolderFrame>* frames) {
  io::TrajectoryReadOptions ro;
  ro.format = io::TrajectoryFormat::kTum;
  auto tum = io::readTrajectory(path, ro);
  if (!tum.ok()) return Status::Error(std::string(kType) + ": " + tum.error());
  if (tum->size() != frames->size()) {
    return Status::Error(std::string(kType) + ": TUM trajectory '" + path.string() + "' has " +
                         std::to_string(tum->size()) + " poses for " +
                         std::to_string(frames->size()) +
                         " frames (expected one per frame, in frame order)");
  }
  for (std::size_t i = 0; i < frames->size(); ++i) {
    (*frames)[i].stamp = tum->stamp(i);
    (*frames)[i].T_world_camera = tum->pose(i);
  }
  return Status::Ok();
}

// The trajectory's format by its first line: a .log header (3 fields) or a TUM pose (8).
Status applyTrajectory(const fs::path& path, const std::vector<std::int64_t>& numbers,
                       bool skip_missing_pose, std::vector<RgbdFolderFrame>* frames,
                       std::size_t* missing) {
  const std::size_t n_fields = firstLineFields(path);
  if (n_fields == 3) return applyRedwoodLog(path, numbers, skip_missing_pose, frames, missing);
  if (n_fields == 8) return applyTumTrajectory(path, frames);
  return Status::Error(std::string(kType) + ": '" + path.string() + "': the first line has " +
                       std::to_string(n_fields) +
                       " fields; expected a .log header 'i j k' (3) or a TUM pose (8)");
}

}  // namespace

Result<std::unique_ptr<RgbdImageFolderReader>> openRedwood(const RgbdFolderParams& params,
                                                           const std::string& trajectory) {
  std::error_code ec;
  const fs::path& folder = params.folder;
  if (Status s = detail::checkDatasetFolder(kType, "dataset", folder); !s) return s;
  for (const char* sub : {"image", "depth"}) {
    if (!fs::is_directory(folder / sub, ec)) {
      return Status::Error(std::string(kType) + ": no " + sub + "/ in '" + folder.string() +
                           "' (expected image/NNNNN.jpg|png and depth/NNNNN.png)");
    }
  }
  const auto depths = numberedFiles(folder / "depth", {".png"});
  const auto colours = numberedFiles(folder / "image", {".jpg", ".png"});
  if (depths.empty()) {
    return Status::Error(std::string(kType) + ": no NNNNN.png in '" + (folder / "depth").string() +
                         "'");
  }
  auto o = folderOptions(kType, folder, params, iclNuimDefaultIntrinsics());
  if (!o.ok()) return o.status();

  std::vector<RgbdFolderFrame> frames;
  std::vector<std::int64_t> numbers;
  for (const auto& [n, depth] : depths) {
    auto c = colours.find(n);
    if (c == colours.end()) {
      return Status::Error(std::string(kType) + ": '" + (folder / "depth" / depth).string() +
                           "' has no colour image image/" + fs::path(depth).stem().string() +
                           ".jpg or .png");
    }
    RgbdFolderFrame f;
    f.depth = "depth/" + depth;
    f.color = "image/" + c->second;
    f.stamp = nominalStamp(static_cast<std::size_t>(n), params.rate_hz);
    frames.push_back(std::move(f));
    numbers.push_back(n);
  }

  auto traj_path = findTrajectory(folder, trajectory);
  if (!traj_path.ok()) return traj_path.status();
  std::size_t missing = 0;
  if (!traj_path->empty()) {
    if (Status s =
            applyTrajectory(*traj_path, numbers, params.skip_missing_pose, &frames, &missing);
        !s) {
      return s;
    }
  }
  if (missing > 0) {
    detail::logger("plugin.redwood")
        ->warn("redwood: {} of {} frames have no pose in '{}'; the ground truth leaves them out",
               missing, frames.size(), traj_path->string());
  }
  return RgbdImageFolderReader::create(*o, std::move(frames));
}

Status registerRedwoodReader(core::PluginRegistry& registry) {
  struct Params {
    RgbdFolderParams folder;
    std::string trajectory;
  };
  auto params = [](const core::ParameterMap& p) -> Result<Params> {
    Params params;
    if (Status s = readRgbdFolderParams(p, {"trajectory"}, &params.folder); !s) return s;
    auto trajectory = p.getString("trajectory", "");
    if (!trajectory.ok()) return trajectory.status();
    params.trajectory = *trajectory;
    return params;
  };
  auto open = [](const Params& p) { return openRedwood(p.folder, p.trajectory); };
  return registry.registerDatasetReader(kType, detail::readerFactory(params, open));
}

}  // namespace omnimapper::plugins
