// renderRunReport on a folder the test writes (summary.json from a RunSummary
// via runner::summaryJson, a ground truth, a point-cloud map): every number of
// the evaluation is on the page with its exact value, loop closures are
// drawn where both poses exist, long trajectories are decimated, and a
// missing or malformed summary.json is an error naming the file.
#include "omnimapper/report/run_report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "omnimapper/eval/evaluation.h"
#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/runner/run_record.h"
#include "test_data.h"

namespace omnimapper::report {
namespace {

namespace fs = std::filesystem;

core::Trajectory circle(std::size_t n, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> d(0.0, noise);
  core::Trajectory t;
  for (std::size_t k = 0; k < n; ++k) {
    const double a = 0.01 * static_cast<double>(k);
    const Eigen::Vector3d p(10.0 * std::cos(a) + d(rng), 10.0 * std::sin(a) + d(rng), d(rng));
    const Eigen::Quaterniond q(Eigen::AngleAxisd(a + 0.01 * d(rng), Eigen::Vector3d::UnitZ()));
    EXPECT_TRUE(
        t.append(core::Timestamp(1'000'000'000 + static_cast<std::int64_t>(k) * 100'000'000),
                 core::Pose3(q, p)));
  }
  return t;
}

// A run folder: summary.json for `estimate` with two loop edges (one joining
// a stamp the trajectory does not have), and ground_truth.tum.
fs::path writeRun(const std::string& name, const core::Trajectory& estimate,
                  const core::Trajectory* truth) {
  const fs::path dir = testing::scratchDir(name);
  runner::RunSummary s;
  s.output_dir = dir;
  s.poses = estimate.size();
  s.factors = 2 * estimate.size();
  s.factors_by_plugin = {{"odom", estimate.size()}, {"laser", estimate.size()}};
  s.plugin_time_s = {{"odom", 0.25}, {"laser", 1.5}};
  s.plugin_elements = {{"odom", 100}, {"laser", 50}};
  s.trajectory = estimate;
  s.loop_closure_edges = {{estimate.stamp(0), estimate.stamp(estimate.size() - 1)},
                          {estimate.stamp(1), core::Timestamp(7)}};
  for (int k = 0; k < 5; ++k) {
    runner::CommitRecord c;
    c.stamp_s = k;
    c.update_ms = 1.0 + k;
    c.chi2 = 10.0 - k;
    s.history.push_back(c);
  }
  auto json = runner::summaryJson(s);
  EXPECT_TRUE(json.ok()) << json.error();
  std::ofstream(dir / "summary.json") << *json;
  if (truth != nullptr) {
    EXPECT_TRUE(io::writeTum(dir / "ground_truth.tum", *truth));
  }
  return dir;
}

std::vector<std::pair<std::string, std::string>> evalNumbers(const core::Trajectory& gt,
                                                             const core::Trajectory& est) {
  auto r = eval::evaluate(gt, est);
  EXPECT_TRUE(r.ok()) << r.error();
  const nlohmann::json doc = nlohmann::json::parse(*eval::toJson(*r, eval::EvaluationOptions()));
  std::vector<std::pair<std::string, std::string>> out;
  const nlohmann::json flat = doc.flatten();  // "/ape/rmse" -> value
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    if (!it->is_number()) continue;
    std::string key = it.key().substr(1);
    std::string dotted;
    std::istringstream parts(key);
    for (std::string part; std::getline(parts, part, '/');) {
      const bool index = !part.empty() && std::all_of(part.begin(), part.end(), ::isdigit);
      dotted += index ? "[" + part + "]" : (dotted.empty() ? "" : ".") + part;
    }
    out.emplace_back(dotted, it->dump());
  }
  return out;
}

TEST(RunReport, EveryEvaluationNumberIsOnThePageExactly) {
  const core::Trajectory gt = circle(400, 0.0, 1);
  const core::Trajectory est = circle(400, 0.05, 2);
  const fs::path dir = writeRun("report_numbers", est, &gt);
  auto html = renderRunReport(dir);
  ASSERT_TRUE(html.ok()) << html.error();
  const auto numbers = evalNumbers(*io::readTrajectory(dir / "ground_truth.tum"), est);
  ASSERT_GT(numbers.size(), 30u);
  for (const auto& [key, value] : numbers) {
    EXPECT_NE(html->find("data-key=\"eval." + key + "\" data-value=\"" + value + "\""),
              std::string::npos)
        << key << " = " << value;
  }
  for (const char* plot :
       {"trajectory", "ape_time", "ape_distance", "ape_rotation_time", "rpe_translation_histogram",
        "rpe_rotation_histogram", "update_latency", "chi2"}) {
    EXPECT_NE(html->find(std::string("data-plot=\"") + plot + "\""), std::string::npos) << plot;
  }
  EXPECT_NE(html->find("1 of 2 loop closures drawn"), std::string::npos);
  EXPECT_NE(html->find("data-key=\"plugins.laser.time_s\" data-value=\"1.5\""), std::string::npos);
  EXPECT_NE(html->find("<td>30.000</td>"), std::string::npos) << "laser: 1.5 s / 50 elements";
  EXPECT_NE(html->find("No config.yaml"), std::string::npos);
  EXPECT_NE(html->find("No map image"), std::string::npos);
}

// With trajectory.tum in the folder the page evaluates it, as
// `omnimapper eval --json ground_truth.tum trajectory.tum` does: the TUM
// reader normalises each quaternion twice, the summary's reader once, and a
// rotation error near zero (acos) turns that ulp into a visible digit. The
// KITTI and ICL report tests differed in the last digits of rot_deg before.
TEST(RunReport, WithATrajectoryFileTheNumbersAreThoseOfEval) {
  std::mt19937 rng(11);
  std::normal_distribution<double> tiny(0.0, 1e-7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  core::Trajectory gt, est;
  for (int k = 0; k < 300; ++k) {
    const core::Timestamp t(1'000'000'000 + k * 100'000'000LL);
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    ASSERT_TRUE(gt.append(t, core::Pose3(q, p)));
    const Eigen::Quaterniond dq(1.0, tiny(rng), tiny(rng), tiny(rng));
    ASSERT_TRUE(est.append(t, core::Pose3(q * dq, p)));
  }
  const fs::path dir = writeRun("report_tum_numbers", est, &gt);
  ASSERT_TRUE(io::writeTum(dir / "trajectory.tum", est));
  auto html = renderRunReport(dir);
  ASSERT_TRUE(html.ok()) << html.error();
  const auto numbers = evalNumbers(*io::readTrajectory(dir / "ground_truth.tum"),
                                   *io::readTrajectory(dir / "trajectory.tum"));
  ASSERT_GT(numbers.size(), 30u);
  for (const auto& [key, value] : numbers) {
    EXPECT_NE(html->find("data-key=\"eval." + key + "\" data-value=\"" + value + "\""),
              std::string::npos)
        << key << " = " << value;
  }
}

TEST(RunReport, SummaryTrajectoryRoundTripsExactly) {
  const core::Trajectory est = circle(50, 0.3, 4);
  const fs::path dir = writeRun("report_roundtrip", est, nullptr);
  auto back = readSummaryTrajectory(dir / "summary.json");
  ASSERT_TRUE(back.ok()) << back.error();
  ASSERT_EQ(back->size(), est.size());
  for (std::size_t k = 0; k < est.size(); ++k) {
    EXPECT_EQ(back->stamp(k), est.stamp(k));
    EXPECT_EQ(back->pose(k).translation(), est.pose(k).translation());
    EXPECT_EQ(back->pose(k).rotation().coeffs(), est.pose(k).rotation().coeffs());
  }
  auto html = renderRunReport(dir);
  ASSERT_TRUE(html.ok()) << html.error();
  EXPECT_NE(html->find("No ground_truth.tum in the output folder"), std::string::npos);
}

TEST(RunReport, LongTrajectoriesAreDecimated) {
  const fs::path dir = writeRun("report_decimate", circle(10000, 0.0, 5), nullptr);
  RunReportOptions o;
  o.max_plot_points = 500;
  auto html = renderRunReport(dir, o);
  ASSERT_TRUE(html.ok()) << html.error();
  const std::size_t a = html->find("<polyline class=\"series\"");
  ASSERT_NE(a, std::string::npos);
  const std::size_t b = html->find("/>", a);
  const std::string line = html->substr(a, b - a);
  const std::size_t points = static_cast<std::size_t>(std::count(line.begin(), line.end(), ','));
  EXPECT_LE(points, 500u);
  EXPECT_GE(points, 400u);
}

TEST(RunReport, PointCloudMapIsDrawnFromAbove) {
  const fs::path dir = writeRun("report_cloud", circle(20, 0.0, 6), nullptr);
  std::ofstream pcd(dir / "map.pcd");
  pcd << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
         "WIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n0 0 0\n10 5 1\n5 5 2\n";
  pcd.close();
  auto html = renderRunReport(dir);
  ASSERT_TRUE(html.ok()) << html.error();
  EXPECT_NE(html->find("data-plot=\"map_map_pcd\""), std::string::npos);
  EXPECT_NE(html->find("map.pcd: 3 points seen from above"), std::string::npos);
  EXPECT_NE(html->find("<canvas id=\"map_map_pcd-canvas\" width=\"600\" height=\"300\""),
            std::string::npos);
}

TEST(RunReport, BadFoldersAreErrorsNamingTheFile) {
  const fs::path empty = testing::scratchDir("report_empty");
  auto missing = renderRunReport(empty);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().find("summary.json' not found"), std::string::npos) << missing.error();

  std::ofstream(empty / "summary.json") << "{not json";
  auto malformed = renderRunReport(empty);
  ASSERT_FALSE(malformed.ok());
  EXPECT_NE(malformed.error().find("summary.json: not a JSON object"), std::string::npos)
      << malformed.error();

  std::ofstream(empty / "summary.json") << "{\"format\": \"something else\"}";
  auto other = renderRunReport(empty);
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().find("\"version\": 1"), std::string::npos) << other.error();

  std::ofstream(empty / "summary.json")
      << "{\"format\": \"omnimapper run summary\", \"version\": 1, \"trajectory\": "
         "{\"stamps_ns\": [1], \"poses\": [[0, 0]]}}";
  auto bad_pose = renderRunReport(empty);
  ASSERT_FALSE(bad_pose.ok());
  EXPECT_NE(bad_pose.error().find("trajectory.poses[0]"), std::string::npos) << bad_pose.error();

  RunReportOptions o;
  o.map_pixels = 3;
  EXPECT_FALSE(renderRunReport(empty, o).ok());
}

TEST(RunReport, NonFiniteSummaryNumbersAreRefused) {
  runner::RunSummary s;
  s.final_chi2 = std::nan("");
  auto json = runner::summaryJson(s);
  ASSERT_FALSE(json.ok());
  EXPECT_NE(json.error().find("final_chi2"), std::string::npos) << json.error();
}

}  // namespace
}  // namespace omnimapper::report
