// Issue 16 part 1 in a real browser, on generated data: `omnimapper simulate`
// a laser log, `omnimapper run configs/sim_laser_2d.yaml` (which writes
// report.html), then load the page in headless Chromium and check that it
// loads with no console error, that every plot drew something and that the
// numbers on the page equal `omnimapper eval --json`. Also: `omnimapper
// report` rebuilds the same page from the folder's record alone, `compare`
// writes one page with every run, and a broken page fails the same checks.
// Skips with a message when Chromium is not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "browser_test_util.h"
#include "cli_test_util.h"
#include "omnimapper/report/html_page.h"
#include "report_check.h"

namespace omnimapper {
namespace {

namespace fs = std::filesystem;
using testing::runOmnimapper;
using testing::slurp;

class ReportBrowser : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::freshTempDir("report_browser");
    simulated_ = runOmnimapper({"simulate", "--world", "office", "--sensors", "laser2d,odometry",
                                "--seed", "1", "-o", (dir_ / "office").string()},
                               dir_ / "simulate.txt") == 0;
    const fs::path config = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "sim_laser_2d.yaml";
    ran_ = simulated_ && runOmnimapper({"run", config.string(), "--dataset",
                                        (dir_ / "office" / "carmen" / "sim.log").string(),
                                        "--output", out().string()},
                                       dir_ / "run.txt") == 0;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  void SetUp() override {
    chromium_ = testing::chromiumPath();
    if (chromium_.empty()) {
      GTEST_SKIP() << "Chromium not installed (/usr/bin/chromium or $OMNIMAPPER_CHROMIUM): "
                      "apt-get install chromium (scripts/debian-packages.txt lists it)";
    }
    ASSERT_TRUE(simulated_) << slurp(dir_ / "simulate.txt");
    ASSERT_TRUE(ran_) << slurp(dir_ / "run.txt");
  }

  static fs::path out() { return dir_ / "sim_laser_2d"; }

  static fs::path dir_;
  static bool simulated_;
  static bool ran_;
  std::string chromium_;
};
fs::path ReportBrowser::dir_;
bool ReportBrowser::simulated_ = false;
bool ReportBrowser::ran_ = false;

const std::vector<std::string> kRunPlots = {"trajectory",
                                            "ape_time",
                                            "ape_distance",
                                            "ape_rotation_time",
                                            "rpe_translation_histogram",
                                            "rpe_rotation_histogram",
                                            "update_latency",
                                            "chi2",
                                            "map_map_png"};

TEST_F(ReportBrowser, RunWritesAReportThatLoadsCleanlyWithTheEvalNumbers) {
  for (const char* f : {"report.html", "summary.json", "config.yaml", "ground_truth.tum"}) {
    ASSERT_TRUE(fs::exists(out() / f)) << f;
  }
  const std::string eval = testing::evalJsonOf(out(), dir_ / "eval.txt");
  ASSERT_FALSE(eval.empty()) << slurp(dir_ / "eval.txt");
  const nlohmann::json v = testing::checkReportInBrowser(chromium_, out() / "report.html",
                                                         dir_ / "browser_run", kRunPlots, eval);
  // The run summary's numbers are the ones summary.json holds.
  const nlohmann::json summary = nlohmann::json::parse(slurp(out() / "summary.json"));
  for (const char* key : {"poses", "factors", "elements_read", "loop_closures"}) {
    ASSERT_TRUE(v["numbers"].contains(std::string("summary.") + key)) << key;
    EXPECT_EQ(v["numbers"][std::string("summary.") + key]["value"].get<std::string>(),
              summary[key].dump())
        << key;
  }
  EXPECT_GT(summary["poses"].get<int>(), 10);
  // Per-plugin numbers: both plugins of the config received elements.
  EXPECT_TRUE(v["numbers"].contains("plugins.odom.elements"));
  EXPECT_TRUE(v["numbers"].contains("plugins.laser.time_s"));
  EXPECT_TRUE(v["numbers"].contains("plugins.laser.factors"));
  // The HTML fetches nothing: no src/href that is not a data: URI or a fragment.
  const std::string html = slurp(out() / "report.html");
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_LT(html.size(), 2u << 20) << "the report should stay small";
}

TEST_F(ReportBrowser, ReportCommandRebuildsThePageFromTheRecordAlone) {
  // Only the files the report reads, in a folder of the same name elsewhere.
  const fs::path copy = dir_ / "copy" / out().filename();
  fs::create_directories(copy);
  for (const char* f : {"summary.json", "config.yaml", "ground_truth.tum", "map.png"}) {
    fs::copy_file(out() / f, copy / f);
  }
  ASSERT_EQ(runOmnimapper({"report", copy.string(), "-o", (dir_ / "rebuilt.html").string()},
                          dir_ / "report.txt"),
            0)
      << slurp(dir_ / "report.txt");
  EXPECT_EQ(slurp(dir_ / "rebuilt.html"), slurp(out() / "report.html"));
  // Without summary.json the command fails and says what is missing.
  fs::remove(copy / "summary.json");
  EXPECT_EQ(runOmnimapper({"report", copy.string()}, dir_ / "report_missing.txt"), 1);
  EXPECT_NE(slurp(dir_ / "report_missing.txt").find("summary.json' not found"), std::string::npos)
      << slurp(dir_ / "report_missing.txt");
}

TEST_F(ReportBrowser, CompareWritesOnePageWithEveryRun) {
  const fs::path config = fs::path(OMNIMAPPER_SOURCE_DIR) / "configs" / "sim_laser_2d.yaml";
  const fs::path cmp = dir_ / "compare";
  ASSERT_EQ(runOmnimapper({"compare", config.string(), config.string(), "--dataset",
                           (dir_ / "office" / "carmen" / "sim.log").string(), "-o", cmp.string()},
                          dir_ / "compare.txt"),
            0)
      << slurp(dir_ / "compare.txt");
  const nlohmann::json v = testing::checkReportInBrowser(
      chromium_, cmp / "compare.html", dir_ / "browser_compare", {"overlay_sim"}, "");
  ASSERT_TRUE(v.is_object());
  // Both runs' ATE on the page, equal to the CSV's full-precision cells.
  const std::string csv = slurp(cmp / "compare.csv");
  for (const char* run : {"sim/sim_laser_2d", "sim/sim_laser_2d-2"}) {
    const std::string key = std::string(run) + ".ate_rmse_m";
    ASSERT_TRUE(v["numbers"].contains(key)) << v["numbers"].dump(1);
    EXPECT_NE(csv.find("," + v["numbers"][key]["value"].get<std::string>() + ","),
              std::string::npos)
        << key << " not in\n"
        << csv;
  }
  // The overlay draws the ground truth and both estimates.
  EXPECT_GE(v["plots"]["overlay_sim"].get<double>(), 3.0);
  EXPECT_TRUE(fs::exists(cmp / "sim" / "sim_laser_2d" / "report.html"));
}

TEST_F(ReportBrowser, ABrokenPageFailsTheChecks) {
  report::HtmlPage page("broken");
  page.plot("empty", "<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>");
  page.raw("<script>undefinedFunction();</script>\n");
  const fs::path html = dir_ / "broken.html";
  { std::ofstream(html) << page.html(); }
  const testing::BrowserPage loaded = testing::loadInChromium(chromium_, html, dir_ / "broken");
  ASSERT_TRUE(loaded.verification.is_object()) << loaded.dom;
  EXPECT_FALSE(loaded.verification["ok"].get<bool>());
  ASSERT_EQ(loaded.verification["errors"].size(), 1u) << loaded.verification.dump(1);
  EXPECT_NE(loaded.verification["errors"][0].get<std::string>().find("undefinedFunction"),
            std::string::npos);
  EXPECT_EQ(loaded.verification["empty_plots"], nlohmann::json::array({"empty"}));
  EXPECT_NE(testing::consoleErrors(loaded.log), "") << loaded.log;
}

}  // namespace
}  // namespace omnimapper
