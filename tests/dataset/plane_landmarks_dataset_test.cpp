// plane_landmarks on real data (issue 11, part B; skipped without ../shared/data):
//  - ICL-NUIM livingroom1 frames 0-59, ground truth only: which planes are in
//    view in how many frames (depth at the reference poses; the table of
//    docs/benchmarks.md): floor and back wall always, a second, perpendicular
//    wall in >= 10 frames, no ceiling;
//  - the same frames with configs/icl_rgbd_planes.yaml: distinct planes each
//    observed in >= 10 frames (landmarks.json), among them the floor and two
//    perpendicular walls matching that inventory, and the ATE of odometry
//    only / + planes / + planes + virtual measurements, the last not worse
//    than odometry only (docs/benchmarks.md has the table);
//  - PCL's table_scene_mug_stereo_textured.pcd: the table plane (the largest)
//    agrees within 1 deg / 1 cm with an independent least-squares fit to the
//    cloud's points on it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <regex>
#include <sstream>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/config.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/builtin_plugins.h"
#include "omnimapper/plugins/pcd_sequence_reader.h"
#include "omnimapper/plugins/plane_landmarks.h"
#include "omnimapper/plugins/redwood_reader.h"
#include "omnimapper/runner/run_mapping.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = M_PI / 180.0;

struct IclRun {
  double ate = 1e9;
  runner::RunSummary summary;
  std::string landmarks_json;
};

// Runs configs/icl_rgbd_planes.yaml on the ICL frames, keeping only the
// plugins whose type is in `types`, and returns its ATE against the reference.
IclRun runIcl(const std::vector<std::string>& types, const std::string& tag) {
  IclRun out;
  const fs::path data = testing::dataPath("rgbd/icl_livingroom1_micro");
  plugins::RgbdFolderParams p;
  p.folder = data;
  auto reader = plugins::openRedwood(p, "livingroom1-traj.txt");
  EXPECT_TRUE(reader.ok()) << reader.error();
  if (!reader.ok()) return out;
  const auto gt = (*reader)->groundTruth();
  EXPECT_TRUE(gt.has_value());
  const fs::path dir = testing::scratchDir("icl_planes_" + tag);
  auto config =
      io::loadConfig(fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "icl_rgbd_planes.yaml");
  EXPECT_TRUE(config.ok()) << config.error();
  if (!config.ok()) return out;
  config->dataset.path = data;
  config->output.dir = dir;
  config->logging.level = "warn";
  std::vector<io::PluginConfig> kept;
  for (const io::PluginConfig& pc : config->plugins) {
    if (std::find(types.begin(), types.end(), pc.type) != types.end()) kept.push_back(pc);
  }
  config->plugins = kept;
  core::PluginRegistry registry;
  EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
  auto summary = runner::runMapping(*config, registry);
  EXPECT_TRUE(summary.ok()) << summary.error();
  if (!summary.ok()) return out;
  EXPECT_TRUE(summary->status.ok()) << summary->status.message();
  out.summary = *summary;
  auto est = io::readTrajectory(dir / "trajectory.tum");
  EXPECT_TRUE(est.ok()) << est.error();
  if (!est.ok() || !gt) return out;
  auto result = eval::evaluate(*gt, *est);
  EXPECT_TRUE(result.ok()) << result.error();
  if (!result.ok()) return out;
  out.ate = result->ape.translation.rmse;
  std::ifstream in(dir / "landmarks.json");
  std::stringstream ss;
  ss << in.rdbuf();
  out.landmarks_json = ss.str();
  std::cout << tag << ": " << est->size() << " poses, ATE RMSE " << out.ate << " m, RPE "
            << result->rpe.translation.rmse << " m; factors";
  for (const auto& [plugin, n] : out.summary.factors_by_plugin)
    std::cout << " " << plugin << " " << n;
  std::cout << "\n";
  return out;
}

struct JsonPlane {
  Eigen::Vector3d normal;
  double d = 0.0;
  int observations = 0;
};

// The planes of landmarks.json (the format of landmarks_output.h).
std::vector<JsonPlane> planesOf(const std::string& json) {
  std::vector<JsonPlane> out;
  const std::regex re(
      R"re("normal": \[([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)\], "d": ([-0-9.e+]+), "observations": (\d+))re");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator();
       ++it) {
    JsonPlane p;
    p.normal = Eigen::Vector3d(std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]));
    p.d = std::stod((*it)[4]);
    p.observations = std::stoi((*it)[5]);
    out.push_back(p);
  }
  return out;
}

// ---- ground truth: which planes are in view (independent of the plugin) ----

// A plane of the ICL-NUIM living room in the dataset's world frame (y up),
// found from the depth images at the reference poses.
struct GtPlane {
  Eigen::Vector3d normal;  // world, a coordinate axis (the room is axis-aligned)
  double d = 0.0;          // m; n . p + d = 0
  std::vector<int> pixels = std::vector<int>(60, 0);  // per frame, on the stride-2 grid
  int framesInView(int min_pixels) const {
    return static_cast<int>(
        std::count_if(pixels.begin(), pixels.end(), [&](int c) { return c >= min_pixels; }));
  }
};
constexpr int kInView = 1000;  // stride-2 pixels (4000 of 640 x 480, 1.3 % of the image)

// Every pixel of the 60 frames (stride 2) is moved into the world with its
// reference pose, with a normal from its +-4 px neighbours (central
// differences, the cross product of the two image-axis tangents). A pixel
// whose normal is within 5 deg of a world axis votes for that axis and its
// plane offset (2 cm bins); each axis' bins are then taken greedily, largest
// first, with their neighbours (+-2 cm), as planes. The room's surfaces are
// axis-aligned in ICL-NUIM's world (the planes the plugin fits to the floor
// and the back wall are +y and +x within 0.2 deg), so six axes cover floor,
// ceiling and walls; a surface at another angle (a chair's) is not listed.
std::vector<GtPlane> groundTruthPlanes() {
  std::vector<GtPlane> out;
  plugins::RgbdFolderParams p;
  p.folder = testing::dataPath("rgbd/icl_livingroom1_micro");
  auto reader = plugins::openRedwood(p, "livingroom1-traj.txt");
  EXPECT_TRUE(reader.ok()) << reader.error();
  if (!reader.ok()) return out;
  const auto gt = (*reader)->groundTruth();
  EXPECT_TRUE(gt && gt->size() == 60u);
  if (!gt || gt->size() != 60u) return out;
  struct Bin {
    std::vector<int> pixels = std::vector<int>(60, 0);
    double offset_sum = 0.0;
    long total = 0;
  };
  const std::vector<Eigen::Vector3d> axes = {Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitX(),
                                             Eigen::Vector3d::UnitY(), -Eigen::Vector3d::UnitY(),
                                             Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ()};
  std::vector<std::map<int, Bin>> bins(axes.size());
  constexpr int kStep = 2, kHalf = 4;
  constexpr double kBin = 0.02;
  for (std::size_t f = 0; f < 60; ++f) {
    auto e = (*reader)->next();
    EXPECT_TRUE(e.ok() && e->has_value());
    if (!e.ok() || !e->has_value()) return {};
    core::Element element = **e;
    EXPECT_TRUE((*reader)->load(element).ok());
    const auto* frame = dynamic_cast<const core::RgbdFrame*>(element.raw.get());
    EXPECT_NE(frame, nullptr);
    if (frame == nullptr) return {};
    const core::Image& depth = frame->depth;
    const core::CameraIntrinsics& k = frame->intrinsics;
    const Eigen::Matrix3d R = (*gt)[f].pose.rotationMatrix();
    const Eigen::Vector3d t = (*gt)[f].pose.translation();
    const auto point = [&](int u, int v, Eigen::Vector3d* q) {
      const float z = depth.depth[static_cast<std::size_t>(v) * depth.width + u];
      if (!std::isfinite(z) || z <= 0.0f) return false;
      *q = Eigen::Vector3d((u - k.cx) * z / k.fx, (v - k.cy) * z / k.fy, z);
      return true;
    };
    for (int v = kHalf; v + kHalf < static_cast<int>(depth.height); v += kStep) {
      for (int u = kHalf; u + kHalf < static_cast<int>(depth.width); u += kStep) {
        Eigen::Vector3d c, l, r, a, b;
        if (!point(u, v, &c) || !point(u - kHalf, v, &l) || !point(u + kHalf, v, &r) ||
            !point(u, v - kHalf, &a) || !point(u, v + kHalf, &b))
          continue;
        // A depth edge between the neighbours is no surface.
        if (std::abs(l.z() + r.z() - 2 * c.z()) > 0.01 * c.z() ||
            std::abs(a.z() + b.z() - 2 * c.z()) > 0.01 * c.z())
          continue;
        Eigen::Vector3d n = (r - l).cross(b - a);
        if (!(n.norm() > 0.0)) continue;
        n.normalize();
        if (n.dot(c) > 0.0) n = -n;  // towards the camera
        const Eigen::Vector3d nw = R * n, pw = R * c + t;
        for (std::size_t i = 0; i < axes.size(); ++i) {
          if (nw.dot(axes[i]) < std::cos(5 * kDeg)) continue;
          const double d = -axes[i].dot(pw);
          Bin& bin = bins[i][static_cast<int>(std::lround(d / kBin))];
          ++bin.pixels[f];
          bin.offset_sum += d;
          ++bin.total;
        }
      }
    }
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    std::map<int, Bin>& m = bins[i];
    while (!m.empty()) {
      auto peak = std::max_element(m.begin(), m.end(), [](const auto& x, const auto& y) {
        return x.second.total < y.second.total;
      });
      GtPlane plane;
      plane.normal = axes[i];
      double sum = 0.0;
      long total = 0;
      const int centre = peak->first;
      for (int b = centre - 1; b <= centre + 1; ++b) {
        auto it = m.find(b);
        if (it == m.end()) continue;
        for (int f = 0; f < 60; ++f) plane.pixels[f] += it->second.pixels[f];
        sum += it->second.offset_sum;
        total += it->second.total;
        m.erase(it);
      }
      plane.d = sum / static_cast<double>(total);
      if (plane.framesInView(kInView) > 0) out.push_back(plane);
    }
  }
  return out;
}

// Which planes are in view on the 60 frames: the table of docs/benchmarks.md
// (planes section). The facts the planar SLAM result is judged against: the
// floor and the back wall fill every frame; one more wall, perpendicular to
// the back wall (beside the window), is in view in at least 10 frames; the
// ceiling never is (the camera looks down, 1-17 deg).
TEST(PlaneLandmarksRealData, IclGroundTruthPlanesInView) {
  if (!fs::exists(testing::dataPath("rgbd/icl_livingroom1_micro")))
    GTEST_SKIP() << "no ICL-NUIM data";
  const std::vector<GtPlane> planes = groundTruthPlanes();
  ASSERT_FALSE(planes.empty());
  std::cout << "normal (world, y up) | d (m) | frames with >= " << kInView
            << " px | px in frames 0 / 20 / 40 / 59 (stride 2)\n";
  for (const GtPlane& p : planes) {
    std::cout << p.normal.transpose() << " | " << p.d << " | " << p.framesInView(kInView) << " | "
              << p.pixels[0] << " / " << p.pixels[20] << " / " << p.pixels[40] << " / "
              << p.pixels[59] << "\n";
  }
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  int floors = 0, ceilings = 0, walls10 = 0;
  std::vector<Eigen::Vector3d> wall_normals;
  for (const GtPlane& p : planes) {
    const int frames = p.framesInView(kInView);
    if (p.normal.dot(up) > 0.5 && frames == 60) ++floors;
    if (p.normal.dot(up) < -0.5) ++ceilings;
    if (std::abs(p.normal.dot(up)) < 0.5 && frames >= 10) {
      ++walls10;
      wall_normals.push_back(p.normal);
    }
  }
  EXPECT_GE(floors, 1) << "the floor is in view in every frame";
  EXPECT_EQ(ceilings, 0) << "no ceiling in view";
  EXPECT_GE(walls10, 2);
  int perpendicular_walls = 0;
  for (std::size_t i = 0; i < wall_normals.size(); ++i)
    for (std::size_t j = i + 1; j < wall_normals.size(); ++j)
      perpendicular_walls += std::abs(wall_normals[i].dot(wall_normals[j])) < 0.1;
  EXPECT_GE(perpendicular_walls, 1) << "two perpendicular walls, each in view >= 10 frames";
}

TEST(PlaneLandmarksRealData, IclLivingroomPlanesAndVirtualMeasurements) {
  if (!fs::exists(testing::dataPath("rgbd/icl_livingroom1_micro")))
    GTEST_SKIP() << "no ICL-NUIM data";
  const IclRun odometry = runIcl({"rgbd_odometry", "trajectory"}, "odometry");
  const IclRun planes = runIcl({"rgbd_odometry", "plane_landmarks"}, "planes");
  const IclRun all = runIcl({"rgbd_odometry", "plane_landmarks", "plane_relations"}, "virtual");
  EXPECT_LT(odometry.ate, 0.01);
  EXPECT_LT(planes.ate, 0.01);
  // Virtual measurements reduce the ATE or leave it unchanged: against
  // odometry only within 0.2 mm, against planes alone within 0.1 mm (the
  // solver's and the alignment's noise on a 1 m path; measured 3.62 / 1.45 /
  // 1.45 mm with every frame a keyframe, docs/benchmarks.md).
  EXPECT_LE(all.ate, odometry.ate + 2e-4);
  EXPECT_LE(all.ate, planes.ate + 1e-4);
  ASSERT_EQ(all.summary.factors_by_plugin.count("relations"), 1u);
  EXPECT_GT(all.summary.factors_by_plugin.at("relations"), 0u);

  const std::vector<JsonPlane> found = planesOf(all.landmarks_json);
  ASSERT_FALSE(found.empty()) << all.landmarks_json.substr(0, 500);
  // landmarks.json is in the map frame, the first camera's (the first pose is
  // the identity); the reference pose of frame 0 takes it to ICL's world.
  plugins::RgbdFolderParams p;
  p.folder = testing::dataPath("rgbd/icl_livingroom1_micro");
  auto reader = plugins::openRedwood(p, "livingroom1-traj.txt");
  ASSERT_TRUE(reader.ok()) << reader.error();
  const auto gt = (*reader)->groundTruth();
  ASSERT_TRUE(gt && !gt->empty());
  const core::Pose3 T_world_map = (*gt)[0].pose;
  std::vector<JsonPlane> steady;  // in ICL's world frame (y up)
  for (const JsonPlane& jp : found) {
    if (jp.observations < 10) continue;
    JsonPlane w = jp;
    w.normal = T_world_map.rotationMatrix() * jp.normal;
    w.d = jp.d - w.normal.dot(T_world_map.translation());
    steady.push_back(w);
    std::cout << "steady plane: n " << w.normal.transpose() << ", d " << w.d << ", "
              << w.observations << " frames\n";
  }
  std::cout << found.size() << " planes, " << steady.size() << " seen in >= 10 frames\n";
  // Measured: 10 of 14 (floor, back wall, side wall, window, door frame,
  // cabinet front, side and top, two slanted strips; docs/benchmarks.md).
  EXPECT_GE(steady.size(), 6u);
  // Distinct: no two steady planes are one surface (parallel within 3 deg
  // and offsets within 5 cm).
  for (std::size_t i = 0; i < steady.size(); ++i)
    for (std::size_t j = i + 1; j < steady.size(); ++j)
      EXPECT_FALSE(steady[i].normal.dot(steady[j].normal) > std::cos(3 * kDeg) &&
                   std::abs(steady[i].d - steady[j].d) < 0.05)
          << "planes " << i << " and " << j << " are the same surface";
  // Physical identity against the ground-truth inventory: the floor within
  // 3 deg of up and 2 cm, and two walls -- vertical, perpendicular to each
  // other -- each matching a wall in view in >= 10 frames within 3 deg / 2 cm.
  const std::vector<GtPlane> truth = groundTruthPlanes();
  const auto matches = [&](const JsonPlane& w, bool want_floor) {
    for (const GtPlane& g : truth) {
      // The floor: the upward plane in view in every frame (the cabinet top
      // faces up too, 0.5 m higher, in 25 frames).
      const bool is_floor = g.normal.y() > 0.5 && g.framesInView(kInView) == 60;
      if (is_floor != want_floor || g.framesInView(kInView) < 10) continue;
      if (w.normal.dot(g.normal) > std::cos(3 * kDeg) && std::abs(w.d - g.d) < 0.02) return true;
    }
    return false;
  };
  int floors = 0;
  std::vector<Eigen::Vector3d> walls;
  for (const JsonPlane& w : steady) {
    if (matches(w, true)) ++floors;
    if (std::abs(w.normal.y()) < std::sin(3 * kDeg) && matches(w, false)) walls.push_back(w.normal);
  }
  EXPECT_EQ(floors, 1) << "the floor, once";
  int perpendicular_walls = 0;
  for (std::size_t i = 0; i < walls.size(); ++i)
    for (std::size_t j = i + 1; j < walls.size(); ++j)
      perpendicular_walls += std::abs(walls[i].dot(walls[j])) < std::sin(3 * kDeg);
  EXPECT_GE(walls.size(), 2u) << "the back wall and the wall beside the window";
  EXPECT_GE(perpendicular_walls, 1);
  // The summary counts them.
  EXPECT_EQ(all.summary.landmarks.at("Plane3"), found.size());
}

TEST(PlaneLandmarksRealData, TableScenePlaneMatchesLeastSquaresFit) {
  const fs::path file = testing::dataPath("pointclouds/pcl/table_scene_mug_stereo_textured.pcd");
  if (!fs::exists(file)) GTEST_SKIP() << "no " << file.string();
  auto cloud = plugins::readPcdFile(file);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  ASSERT_TRUE((*cloud)->organized());
  plugins::PlaneExtractionOptions o;
  o.min_inliers = 5000;
  auto planes = plugins::extractPlanes(**cloud, o);
  ASSERT_TRUE(planes.ok()) << planes.error();
  ASSERT_FALSE(planes->empty());
  const plugins::PlaneFit& table = planes->front();
  std::size_t valid = 0;
  for (const auto& p : (*cloud)->points) valid += p.allFinite();
  std::cout << planes->size() << " planes; table: " << table.count << " of " << valid
            << " points, n = " << table.normal.transpose() << ", d = " << table.d
            << ", rms = " << table.rms << " m\n";
  EXPECT_GT(table.count, valid / 4) << "the table is the dominant surface";
  // An independent total least squares fit (SVD) of every cloud point within
  // 1 cm of the plane whose projection falls inside the plane's hull.
  const Eigen::Vector4d plane = table.coefficients();
  const auto hull2 = plugins::projectToPlane(table.hull, plane);
  std::vector<Eigen::Vector3d> inliers;
  for (const auto& pf : (*cloud)->points) {
    if (!pf.allFinite()) continue;
    const Eigen::Vector3d p = pf.cast<double>();
    if (std::abs(table.distance(p)) > 0.01) continue;
    const Eigen::Vector2d q = plugins::projectToPlane({p}, plane)[0];
    bool inside = true;  // left of every counter-clockwise hull edge
    for (std::size_t i = 0; i < hull2.size() && inside; ++i) {
      const Eigen::Vector2d e = hull2[(i + 1) % hull2.size()] - hull2[i], r = q - hull2[i];
      inside = e.x() * r.y() - e.y() * r.x() >= 0.0;
    }
    if (!inside) continue;
    inliers.push_back(p);
  }
  ASSERT_GT(inliers.size(), 1000u);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : inliers) c += p;
  c /= static_cast<double>(inliers.size());
  Eigen::MatrixXd A(inliers.size(), 3);
  for (std::size_t i = 0; i < inliers.size(); ++i) A.row(i) = (inliers[i] - c).transpose();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  Eigen::Vector3d n = svd.matrixV().col(2);
  if (n.dot(table.normal) < 0) n = -n;
  const double d = -n.dot(c);
  const double angle = std::acos(std::min(1.0, n.dot(table.normal)));
  std::cout << inliers.size() << " inliers; LS fit n = " << n.transpose() << ", d = " << d
            << "; angle " << angle / kDeg << " deg, offset " << std::abs(d - table.d) << " m\n";
  EXPECT_LT(angle, 1.0 * kDeg);
  EXPECT_LT(std::abs(d - table.d), 0.01);
}

}  // namespace
}  // namespace omnimapper
