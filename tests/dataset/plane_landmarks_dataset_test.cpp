// plane_landmarks on real data (issue 11, part B; skipped without ../shared/data):
//  - ICL-NUIM livingroom1 frames 0-59 with configs/icl_rgbd_planes.yaml: at
//    least 4 planes each observed from >= 10 keyframes (landmarks.json), and
//    the ATE of odometry only / + planes / + planes + virtual measurements,
//    the last not worse than odometry only (docs/benchmarks.md has the table);
//  - PCL's table_scene_mug_stereo_textured.pcd: the table plane (the largest)
//    agrees within 1 deg / 1 cm with an independent least-squares fit to the
//    cloud's points on it.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <fstream>
#include <iostream>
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
  std::cout << tag << ": " << est->size() << " poses, ATE RMSE " << out.ate << " m\n";
  return out;
}

struct JsonPlane {
  Eigen::Vector3d normal;
  int observations = 0;
};

// The planes of landmarks.json (the format of landmarks_output.h).
std::vector<JsonPlane> planesOf(const std::string& json) {
  std::vector<JsonPlane> out;
  const std::regex re(
      R"re("normal": \[([-0-9.e+]+), ([-0-9.e+]+), ([-0-9.e+]+)\], "d": [-0-9.e+]+, "observations": (\d+))re");
  for (auto it = std::sregex_iterator(json.begin(), json.end(), re); it != std::sregex_iterator();
       ++it) {
    JsonPlane p;
    p.normal = Eigen::Vector3d(std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]));
    p.observations = std::stoi((*it)[4]);
    out.push_back(p);
  }
  return out;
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
  // solver's and the alignment's noise on a 1 m path; measured 2.16 / 1.19 /
  // 1.21 mm, docs/benchmarks.md).
  EXPECT_LE(all.ate, odometry.ate + 2e-4);
  EXPECT_LE(all.ate, planes.ate + 1e-4);
  ASSERT_EQ(all.summary.factors_by_plugin.count("relations"), 1u);
  EXPECT_GT(all.summary.factors_by_plugin.at("relations"), 0u);

  const std::vector<JsonPlane> found = planesOf(all.landmarks_json);
  ASSERT_FALSE(found.empty()) << all.landmarks_json.substr(0, 500);
  std::vector<JsonPlane> steady;
  for (const JsonPlane& p : found)
    if (p.observations >= 10) steady.push_back(p);
  std::cout << found.size() << " planes, " << steady.size() << " seen from >= 10 keyframes\n";
  EXPECT_GE(steady.size(), 4u);
  // Floor and walls: among the steady planes, a perpendicular pair exists.
  int perpendicular = 0;
  for (std::size_t i = 0; i < steady.size(); ++i)
    for (std::size_t j = i + 1; j < steady.size(); ++j)
      perpendicular += std::abs(steady[i].normal.dot(steady[j].normal)) < std::sin(5 * kDeg);
  EXPECT_GE(perpendicular, 2);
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
