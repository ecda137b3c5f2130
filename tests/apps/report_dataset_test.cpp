// Issue 16's "Done when" on the real data in ../shared/data: `omnimapper run`
// with the laser (configs/laser_2d.yaml, CSAIL corrected log), lidar
// (configs/kitti_lidar.yaml, KITTI 00 scans 80-100) and RGB-D
// (configs/icl_rgbd.yaml, ICL-NUIM livingroom1 frames 0-59) configs writes
// report.html, and the page passes the headless-Chromium checks: no console
// error, every plot drawn, every `eval --json` number on the page.
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "browser_test_util.h"
#include "cli_test_util.h"
#include "report_check.h"
#include "test_data.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

void runAndCheck(const std::string& config, const fs::path& data, std::vector<std::string> plots) {
  const std::string chromium = testing::chromiumPath();
  if (chromium.empty()) GTEST_SKIP() << "Chromium not installed (/usr/bin/chromium)";
  if (!fs::exists(data)) GTEST_SKIP() << data << " not found (OMNIMAPPER_DATA)";
  const fs::path dir = testing::scratchDir("report_" + fs::path(config).stem().string());
  const fs::path out = dir / "out";
  const fs::path cfg = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / config;
  ASSERT_EQ(
      runOmnimapper({"run", cfg.string(), "--dataset", data.string(), "--output", out.string()},
                    dir / "run.txt"),
      0)
      << slurp(dir / "run.txt");
  ASSERT_TRUE(fs::exists(out / "report.html"));
  ASSERT_TRUE(fs::exists(out / "ground_truth.tum")) << "each of these datasets has a reference";
  const std::string eval = testing::evalJsonOf(out, dir / "eval.txt");
  ASSERT_FALSE(eval.empty()) << slurp(dir / "eval.txt");
  for (const char* p :
       {"trajectory", "ape_time", "ape_distance", "ape_rotation_time", "rpe_translation_histogram",
        "rpe_rotation_histogram", "update_latency", "chi2"}) {
    plots.emplace_back(p);
  }
  const auto v =
      testing::checkReportInBrowser(chromium, out / "report.html", dir / "browser", plots, eval);
  std::cout << config << ": report.html " << fs::file_size(out / "report.html") << " bytes, "
            << (v.is_object() ? v["plots"].dump() : std::string("no verification")) << "\n";
}

TEST(ReportDataset, Laser2dCsail) {
  runAndCheck("laser_2d.yaml", testing::dataPath("laser2d/radish_corrected/csail-corrected.log.gz"),
              {"map_map_png"});
}

TEST(ReportDataset, KittiLidar) {
  runAndCheck("kitti_lidar.yaml", testing::dataPath("lidar3d/kitti00_velodyne_80_100"),
              {"map_map_pcd"});
}

TEST(ReportDataset, IclRgbd) {
  runAndCheck("icl_rgbd.yaml", testing::dataPath("rgbd/icl_livingroom1_micro"), {});
}

}  // namespace
}  // namespace omnimapper
