// runner::runCompare on the bundled csv_log example (configs/data/odometry_gps_2d,
// written by scripts/make_example_data.py with its ground_truth.tum): the
// odometry + GPS config against dead reckoning, plus a broken config that must
// become a row with its error, a dataset without ground truth, and the
// --ground-truth override.
#include "omnimapper/runner/compare.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "omnimapper/plugins/builtin_plugins.h"
#include "test_data.h"

namespace omnimapper::runner {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kSource = OMNIMAPPER_SOURCE_DIR;

std::string readText(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// RFC 4180: quoted fields may hold commas, doubled quotes and newlines.
std::vector<std::vector<std::string>> parseCsv(const std::string& text) {
  std::vector<std::vector<std::string>> rows(1);
  std::string field;
  bool quoted = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        field += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      rows.back().push_back(field);
      field.clear();
    } else if (c == '\n') {
      rows.back().push_back(field);
      field.clear();
      rows.emplace_back();
    } else {
      field += c;
    }
  }
  EXPECT_FALSE(quoted) << "unterminated quote";
  if (rows.back().empty()) rows.pop_back();  // the final newline
  return rows;
}

struct Fixture {
  explicit Fixture(const std::string& name) : dir(omnimapper::testing::scratchDir(name)) {
    EXPECT_TRUE(plugins::registerBuiltinPlugins(registry).ok());
    options.configs = {kSource / "configs/odometry_gps_2d.yaml",
                       kSource / "configs/odometry_2d.yaml"};
    options.datasets = {kSource / "configs/data/odometry_gps_2d"};
    options.output_dir = dir / "out";
    options.log_level = "warn";
  }
  fs::path dir;
  core::PluginRegistry registry;
  CompareOptions options;
};

// A run of the example: evaluated, every number set, the run's outputs written.
void expectCompleteRow(const CompareRow& row) {
  EXPECT_TRUE(row.ok) << row.status;
  EXPECT_EQ(row.status, "ok");
  EXPECT_EQ(row.dataset, "odometry_gps_2d");
  EXPECT_EQ(row.ground_truth, kSource / "configs/data/odometry_gps_2d/ground_truth.tum");
  EXPECT_EQ(row.poses, 61u);  // 60 s, one pose per second
  ASSERT_TRUE(row.ate_rmse_m && row.ate_max_m && row.rpe_trans_rmse_m && row.rpe_rot_rmse_deg &&
              row.runtime_s && row.realtime_factor && row.peak_memory_mib && row.loop_closures);
  EXPECT_GE(*row.ate_max_m, *row.ate_rmse_m);
  EXPECT_GT(*row.runtime_s, 0.0);
  EXPECT_GT(*row.realtime_factor, 1.0);  // 60 s of data, offline
  EXPECT_GT(*row.peak_memory_mib, 1.0);
  EXPECT_EQ(*row.loop_closures, 0u);
  EXPECT_TRUE(row.drift_too_short);  // 60 m of path, KITTI segments start at 100 m
  EXPECT_FALSE(row.drift_percent.has_value());
  EXPECT_TRUE(fs::is_regular_file(row.output_dir / "trajectory.tum"));
}

// CSV: a header and one row per run with the documented columns, numbers that parse.
void expectCsvOfRows(const fs::path& path, const std::vector<CompareRow>& rows) {
  const auto csv = parseCsv(readText(path));
  ASSERT_EQ(csv.size(), rows.size() + 1);
  EXPECT_THAT(csv[0],
              ::testing::ElementsAre("dataset", "config", "poses", "ate_rmse_m", "ate_max_m",
                                     "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "drift_percent",
                                     "drift_deg_per_100m", "runtime_s", "realtime_factor",
                                     "peak_memory_mib", "loop_closures", "status", "note"));
  for (std::size_t k = 1; k < csv.size(); ++k) {
    ASSERT_EQ(csv[k].size(), csv[0].size());
    EXPECT_EQ(csv[k][1], rows[k - 1].config);
    EXPECT_EQ(csv[k][13], "ok");
    EXPECT_EQ(csv[k][7], "");  // drift blank: too short
    EXPECT_NEAR(std::stod(csv[k][3]), *rows[k - 1].ate_rmse_m, 1e-6);
    for (int col : {2, 4, 5, 6, 9, 10, 11, 12}) EXPECT_NO_THROW((void)std::stod(csv[k][col]));
  }
}

// Markdown: header, separator, one line per run, all with the same column count.
void expectMarkdownTable(const std::string& md, std::size_t runs) {
  EXPECT_THAT(md, HasSubstr("| dataset | config | poses | ATE RMSE (m) |"));
  std::istringstream lines(md);
  std::string line;
  std::size_t table_lines = 0;
  while (std::getline(lines, line)) {
    if (line.empty() || line[0] != '|') continue;
    ++table_lines;
    EXPECT_EQ(std::count(line.begin(), line.end(), '|'), 15) << line;
  }
  EXPECT_EQ(table_lines, runs + 2);
}

TEST(CompareTest, GpsBeatsDeadReckoningAndEveryFileIsComplete) {
  Fixture f("compare_two_configs");
  std::vector<std::string> seen;
  f.options.on_row = [&](const CompareRow& r) { seen.push_back(r.config); };
  auto r = runCompare(f.options, f.registry);
  ASSERT_TRUE(r.ok()) << r.error();
  EXPECT_THAT(seen, ::testing::ElementsAre("odometry_gps_2d", "odometry_2d"));
  ASSERT_EQ(r->rows.size(), 2u);
  EXPECT_EQ(r->succeeded(), 2u);
  const CompareRow& gps = r->rows[0];
  const CompareRow& odo = r->rows[1];
  expectCompleteRow(gps);
  expectCompleteRow(odo);
  EXPECT_EQ(gps.output_dir, f.options.output_dir / "odometry_gps_2d" / "odometry_gps_2d");
  // GPS bounds the drift: sigma 0.5 m fixes against 2 % scale error and a yaw bias.
  ASSERT_TRUE(gps.ate_rmse_m && odo.ate_rmse_m);
  EXPECT_LT(*gps.ate_rmse_m, 0.3);
  EXPECT_LT(*gps.ate_rmse_m, 0.6 * *odo.ate_rmse_m);

  ASSERT_EQ(r->csv, f.options.output_dir / "compare.csv");
  expectCsvOfRows(r->csv, r->rows);
  const std::string md = readText(r->markdown);
  expectMarkdownTable(md, 2);
  EXPECT_THAT(md, HasSubstr("| odometry_gps_2d | odometry_gps_2d | 61 |"));
  EXPECT_THAT(md, HasSubstr("| odometry_gps_2d | odometry_2d | 61 |"));
  EXPECT_THAT(md, HasSubstr("(odometry_gps_2d/overlay.svg)"));

  // The overlay: a complete SVG with the ground truth and both estimates.
  ASSERT_EQ(r->overlays.size(), 1u);
  EXPECT_EQ(r->overlays[0], f.options.output_dir / "odometry_gps_2d" / "overlay.svg");
  const std::string svg = readText(r->overlays[0]);
  EXPECT_EQ(svg.rfind("<?xml", 0), 0u);
  EXPECT_THAT(svg, HasSubstr("</svg>"));
  EXPECT_THAT(svg, HasSubstr(">ground truth<"));
  EXPECT_THAT(svg, HasSubstr(">odometry_gps_2d<"));
  EXPECT_THAT(svg, HasSubstr(">odometry_2d<"));
  // Atomic writes leave no temporary files behind.
  for (const auto& e : fs::recursive_directory_iterator(f.options.output_dir)) {
    EXPECT_THAT(e.path().filename().string(), ::testing::Not(HasSubstr(".tmp")));
  }
}

TEST(CompareTest, AFailingRunIsARowAndTheOthersGoOn) {
  Fixture f("compare_failing_run");
  const fs::path bad = f.dir / "bad, \"config\".yaml";
  std::ofstream(bad) << "dataset: {type: csv_log, path: x}\nplugins:\n  - {type: no_such_plugin, "
                        "name: p}\n";
  f.options.configs.insert(f.options.configs.begin() + 1, bad);
  auto r = runCompare(f.options, f.registry);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->rows.size(), 3u);
  EXPECT_EQ(r->succeeded(), 2u);
  const CompareRow& row = r->rows[1];
  EXPECT_FALSE(row.ok);
  EXPECT_THAT(row.status, HasSubstr("no_such_plugin"));
  EXPECT_EQ(row.config, "bad___config_");
  EXPECT_FALSE(row.ate_rmse_m.has_value());
  EXPECT_FALSE(row.runtime_s.has_value());
  EXPECT_TRUE(r->rows[2].ok) << r->rows[2].status;
  // The error, with its commas and quotes, stays one CSV field.
  const auto csv = parseCsv(readText(r->csv));
  ASSERT_EQ(csv.size(), 4u);
  ASSERT_EQ(csv[2].size(), 15u);
  EXPECT_EQ(csv[2][13], row.status);
  EXPECT_EQ(csv[2][3], "n/a");
}

TEST(CompareTest, EveryRunFailingIsReportedNotThrown) {
  Fixture f("compare_all_fail");
  f.options.datasets = {f.dir / "missing"};
  auto r = runCompare(f.options, f.registry);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->rows.size(), 2u);
  EXPECT_EQ(r->succeeded(), 0u);
  EXPECT_THAT(r->rows[0].status, HasSubstr("does not exist"));
  EXPECT_TRUE(fs::is_regular_file(r->markdown));
}

TEST(CompareTest, WithoutGroundTruthTheAccuracyIsNotAvailableAndTheOverrideWorks) {
  Fixture f("compare_ground_truth");
  // The same data without ground_truth.tum: the reader has no reference.
  const fs::path data = f.dir / "data" / "plain";
  fs::create_directories(data);
  for (const char* file : {"odometry.csv", "gps.csv"}) {
    fs::copy_file(kSource / "configs/data/odometry_gps_2d" / file, data / file);
  }
  f.options.datasets = {data, data};
  f.options.ground_truths = {"", kSource / "configs/data/odometry_gps_2d/ground_truth.tum"};
  auto r = runCompare(f.options, f.registry);
  ASSERT_TRUE(r.ok()) << r.error();
  ASSERT_EQ(r->rows.size(), 4u);
  EXPECT_EQ(r->succeeded(), 4u);
  EXPECT_EQ(r->rows[0].dataset, "plain");
  EXPECT_EQ(r->rows[2].dataset, "plain-2");
  EXPECT_FALSE(r->rows[0].ate_rmse_m.has_value());
  EXPECT_THAT(r->rows[0].note, HasSubstr("no ground truth"));
  EXPECT_TRUE(r->rows[0].runtime_s.has_value());
  ASSERT_TRUE(r->rows[2].ate_rmse_m.has_value());
  EXPECT_LT(*r->rows[2].ate_rmse_m, *r->rows[3].ate_rmse_m);
  const std::string md = readText(r->markdown);
  EXPECT_THAT(md, HasSubstr("| plain | odometry_gps_2d | 61 | n/a | n/a |"));
  EXPECT_THAT(md, HasSubstr("- plain / odometry_gps_2d: no ground truth"));
  EXPECT_EQ(r->overlays.size(), 2u);
  EXPECT_THAT(readText(r->overlays[0]), HasSubstr("(unaligned)"));
}

TEST(CompareTest, InvalidOptionsAreAnError) {
  Fixture f("compare_invalid");
  f.options.ground_truths = {"a", "b"};
  auto r = runCompare(f.options, f.registry);
  ASSERT_FALSE(r.ok());
  EXPECT_THAT(r.error(), HasSubstr("2 ground-truth files for 1 datasets"));
  f.options.ground_truths.clear();
  f.options.configs.clear();
  EXPECT_FALSE(runCompare(f.options, f.registry).ok());
}

}  // namespace
}  // namespace omnimapper::runner
