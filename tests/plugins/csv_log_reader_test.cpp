// io::CsvLogReader: merging per-sensor files in time order, stream and window
// modes, per-sensor cursors, lazy loading from file + byte offset, the memory
// budget, and malformed / unsorted / duplicate input under each policy.
#include "omnimapper/plugins/csv_log_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "omnimapper/core/data/memory_budget.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using omnimapper::testing::writeFile;
using io::NumericRecord;
using io::OrderPolicy;

using core::Timestamp;
using ::testing::HasSubstr;

Timestamp sec(double s) { return Timestamp::fromSeconds(s); }

// odometry at 0, 0.5, 1.0, ... 3.0; gps at 0, 1, 2, 3.
std::filesystem::path fixture(const std::string& name) {
  const auto dir = testing::scratchDir(name);
  std::string odom = "t,x,y,theta\n";
  for (int i = 0; i <= 6; ++i) {
    odom +=
        std::to_string(0.5 * i) + "," + std::to_string(i) + ",0," + std::to_string(0.1 * i) + "\n";
  }
  writeFile(dir / "odometry.csv", odom);
  writeFile(dir / "gps.csv",
            "# t,x,y\n0,0.1,0.2\n1,1.1,1.2\n\n# a comment\n2,2.1,2.2\n3,3.1,3.2\n");
  writeFile(dir / "notes.txt", "not a sensor");
  return dir;
}

std::unique_ptr<CsvLogReader> open(const std::filesystem::path& dir,
                                   OrderPolicy policy = OrderPolicy::kFail) {
  CsvLogOptions o;
  o.folder = dir;
  o.error_policy = policy;
  return omnimapper::testing::valueOrNull(CsvLogReader::open(o));
}

// The error of opening `dir` (which must fail) with the default options.
std::string openError(const std::filesystem::path& dir) {
  CsvLogOptions o;
  o.folder = dir;
  return omnimapper::testing::errorOf(CsvLogReader::open(o));
}

using omnimapper::testing::drain;

TEST(CsvLogReaderTest, MergesFilesInTimeOrderWithNamedColumns) {
  auto reader = open(fixture("csv_merge"));
  ASSERT_TRUE(reader);
  EXPECT_EQ(reader->sensors(), (std::vector<std::string>{"gps", "odometry"}));
  EXPECT_EQ(reader->extent()->elements, 11u);
  EXPECT_EQ(reader->extent()->span.start, sec(0));
  EXPECT_EQ(reader->extent()->span.end, sec(3));
  EXPECT_EQ(reader->columns("gps"), (std::vector<std::string>{"x", "y"}));
  const auto all = drain(*reader);
  ASSERT_EQ(all.size(), 11u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, i);
    if (i > 0) {
      EXPECT_LE(all[i - 1].stamp, all[i].stamp);
    }
    ASSERT_TRUE(all[i].hasRaw());  // eager by default
  }
  // Equal stamps: by sensor id (gps before odometry).
  EXPECT_EQ(all[0].sensor, "gps");
  EXPECT_EQ(all[1].sensor, "odometry");
  const auto gps2 = all[3].rawAs<NumericRecord>();  // t = 1: gps, then odometry at [4]
  ASSERT_TRUE(gps2);
  EXPECT_EQ(all[3].sensor, "gps");
  EXPECT_EQ(all[4].sensor, "odometry");
  EXPECT_DOUBLE_EQ(*gps2->get("x"), 1.1);
  EXPECT_DOUBLE_EQ(*gps2->get("y"), 1.2);
  EXPECT_FALSE(gps2->get("z").has_value());
  EXPECT_EQ(all[3].location.line, 3u);  // header is line 1
  // Comments and blank lines are skipped, lines still counted.
  EXPECT_EQ(all[9].sensor, "gps");
  EXPECT_EQ(all[9].location.line, 7u);
}

TEST(CsvLogReaderTest, WindowModeAndPerSensorCursorsKeepIds) {
  auto reader = open(fixture("csv_window"));
  ASSERT_TRUE(reader);
  const auto window = omnimapper::testing::drainWindow(*reader, sec(1.0), sec(2.0));
  ASSERT_EQ(window.size(), 5u);  // gps 1, odom 1.0, odom 1.5, gps 2, odom 2.0
  for (const auto& e : window) {
    EXPECT_GE(e.stamp, sec(1.0));
    EXPECT_LE(e.stamp, sec(2.0));
  }
  auto fresh = open(fixture("csv_cursor"));
  std::vector<core::ElementId> merged_ids;
  for (const auto& e : drain(*fresh)) {
    if (e.sensor == "gps") merged_ids.push_back(e.id);
  }
  auto per_sensor = open(fixture("csv_cursor2"));
  std::vector<core::ElementId> gps_ids;
  while (true) {
    auto e = per_sensor->next("gps");
    ASSERT_TRUE(e.ok());
    if (!e->has_value()) break;
    gps_ids.push_back((*e)->id);
  }
  EXPECT_EQ(gps_ids, merged_ids);
  EXPECT_FALSE(per_sensor->next("lidar").ok());
}

TEST(CsvLogReaderTest, LazyModeLoadsFromFileAndOffsetUnderABudget) {
  const auto dir = fixture("csv_lazy");
  auto reader = open(dir);
  ASSERT_TRUE(reader);
  core::ReaderOptions o;
  o.load_raw = false;
  ASSERT_TRUE(reader->setOptions(o).ok());
  auto budget = std::make_shared<core::MemoryBudget>();
  reader->setMemoryBudget(budget);
  auto all = drain(*reader);
  ASSERT_EQ(all.size(), 11u);
  for (const auto& e : all) {
    EXPECT_FALSE(e.hasRaw());
    EXPECT_NE(e.location.byte_offset, core::ElementLocation::kUnset);
  }
  EXPECT_EQ(budget->used(), 0u);
  core::Element last = all.back();  // odometry, t = 3
  ASSERT_TRUE(reader->load(last).ok());
  const auto rec = last.rawAs<NumericRecord>();
  ASSERT_TRUE(rec);
  EXPECT_DOUBLE_EQ(*rec->get("x"), 6.0);
  EXPECT_NEAR(*rec->get("theta"), 0.6, 1e-12);
  EXPECT_GT(budget->used(), 0u);
  budget->release(last);
  EXPECT_EQ(budget->used(), 0u);

  // A file changed behind the reader's back is an error, not wrong data.
  writeFile(dir / "odometry.csv", "t,x,y,theta\n9,9,9,9\n");
  core::Element stale = all.back();
  const core::Status s = reader->load(stale);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("odometry.csv"));
}

TEST(CsvLogReaderTest, ReportsMalformedLinesWithFileAndLine) {
  const auto dir = testing::scratchDir("csv_malformed");
  writeFile(dir / "gps.csv", "t,x,y\n0,1,2\n1,1\n2,3,4\n3,a,4\n4,5,6\n");
  EXPECT_THAT(openError(dir),
              HasSubstr("gps.csv:3: expected 3 comma-separated fields (t,x,y), found 2"));
  auto skip = open(dir, OrderPolicy::kSkip);
  ASSERT_TRUE(skip);
  EXPECT_EQ(skip->extent()->elements, 3u);  // 0, 2, 4
  EXPECT_EQ(skip->stats().malformed_skipped, 2u);

  const struct {
    const char* text;
    const char* error;
  } kBadFiles[] = {
      {"t,x,y\n0,1,2\n1,nan,2\n", "gps.csv:3: column 'x': 'nan' is not a finite number"},
      {"x,y\n1,2\n", "gps.csv:1: the header's first column must be the time"},
      {"t,x,x\n1,2,3\n", "gps.csv:1: column 'x' appears twice"},
      {"", "gps.csv: empty file"},
      {"t_ns,x\n1000,1\nabc,2\n", "gps.csv:3: time column 't_ns'"},
  };
  for (const auto& bad : kBadFiles) {
    writeFile(dir / "gps.csv", bad.text);
    EXPECT_THAT(openError(dir), HasSubstr(bad.error)) << bad.text;
  }
}

TEST(CsvLogReaderTest, UnsortedAndDuplicateStampsFollowThePolicy) {
  const auto dir = testing::scratchDir("csv_order");
  const char* kUnsorted = "t,v\n0,0\n2,2\n1,1\n2,9\n3,3\n";
  writeFile(dir / "odo.csv", kUnsorted);
  EXPECT_THAT(openError(dir),
              HasSubstr("odo.csv:4: timestamp 1.000000000 s is before the one at line 3"));
  writeFile(dir / "odo.csv", "t,v\n0,0\n1,1\n1,9\n");
  EXPECT_THAT(openError(dir), HasSubstr("odo.csv:4: timestamp 1.000000000 s repeats"));

  writeFile(dir / "odo.csv", kUnsorted);
  auto skip = open(dir, OrderPolicy::kSkip);
  ASSERT_TRUE(skip);
  auto kept = drain(*skip);
  ASSERT_EQ(kept.size(), 3u);  // 0, 2, 3
  EXPECT_EQ(skip->stats().dropped_unsorted, 1u);
  EXPECT_EQ(skip->stats().dropped_duplicates, 1u);
  EXPECT_DOUBLE_EQ(*kept[1].rawAs<NumericRecord>()->get("v"), 2.0);

  auto reorder = open(dir, OrderPolicy::kReorder);
  ASSERT_TRUE(reorder);
  auto sorted = drain(*reorder);
  ASSERT_EQ(sorted.size(), 4u);  // 0, 1, 2 (first of the two), 3
  EXPECT_EQ(sorted[1].stamp, sec(1));
  EXPECT_DOUBLE_EQ(*sorted[2].rawAs<NumericRecord>()->get("v"), 2.0);
  EXPECT_EQ(sorted[1].location.line, 4u);
  EXPECT_EQ(reorder->stats().dropped_duplicates, 1u);
}

TEST(CsvLogReaderTest, FolderErrorsNameThePath) {
  CsvLogOptions o;
  o.folder = "/nonexistent/csv_log";
  EXPECT_THAT(CsvLogReader::open(o).error(), HasSubstr("'/nonexistent/csv_log' does not exist"));
  const auto empty = testing::scratchDir("csv_empty");
  o.folder = empty;
  EXPECT_THAT(CsvLogReader::open(o).error(), HasSubstr("no <sensor>.csv files"));
  o.folder = fixture("csv_sensors");
  o.sensors = {"gsp"};
  EXPECT_THAT(CsvLogReader::open(o).error(), HasSubstr("sensor 'gsp': no file"));
  EXPECT_THAT(CsvLogReader::open(o).error(), HasSubstr("did you mean 'gps'?"));
  o.sensors = {"gps"};
  auto only = CsvLogReader::open(o);
  ASSERT_TRUE(only.ok());
  EXPECT_EQ((*only)->sensors(), std::vector<std::string>{"gps"});
}

TEST(CsvLogReaderTest, RegisteredFactoryChecksParameters) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerCsvLogReader(registry).ok());
  EXPECT_FALSE(registerCsvLogReader(registry).ok());  // already registered
  core::ParameterMap p("dataset.params");
  p.set("path", fixture("csv_factory").string(), 3);
  p.set("sensors", "gps, odometry", 4);
  auto made = registry.createDatasetReader("csv_log", "dataset", p);
  ASSERT_TRUE(made.ok()) << made.error();
  EXPECT_EQ((*made)->sensors().size(), 2u);
  p.set("error_polcy", "skip", 5);
  auto typo = registry.createDatasetReader("csv_log", "dataset", p);
  ASSERT_FALSE(typo.ok());
  EXPECT_THAT(
      typo.error(),
      HasSubstr(
          "dataset.params.error_polcy (line 5): unknown parameter; did you mean 'error_policy'?"));
}

}  // namespace
}  // namespace omnimapper::plugins
