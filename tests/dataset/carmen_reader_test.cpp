// The carmen reader and io::carmen_log on logs the tests write: message
// layouts, stamps (spread, policies), sensors, lazy loading, gzip, errors;
// the real Radish logs are read in carmen_dataset_test.cpp.
#include "omnimapper/plugins/carmen_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "omnimapper/core/plugin/plugin_registry.h"
#include "omnimapper/io/carmen_log.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using omnimapper::testing::errorOf;
using ::testing::HasSubstr;
using omnimapper::testing::drain;
namespace fs = std::filesystem;

std::string flaser(int n, double r, double x, double y, double th, const std::string& t) {
  std::string line = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) line += " " + std::to_string(r + 0.01 * i);
  line += " " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(th);
  line += " " + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(th);
  return line + " " + t + " host " + t;
}

fs::path writeLog(const std::string& name, const std::string& text) {
  const fs::path dir = omnimapper::testing::scratchDir("carmen_" + name);
  const fs::path p = dir / (name + ".log");
  std::ofstream(p) << text;
  return p;
}

constexpr auto openOk = omnimapper::testing::openReader<CarmenReader, CarmenReaderOptions>;
constexpr auto openError = omnimapper::testing::openReaderError<CarmenReader, CarmenReaderOptions>;

const std::string kLog =
    "# a comment\n"
    "PARAM robot_front_laser_max 30 0.0 host 0.0\n"
    "ODOM 0 0 0 0.1 0.2 0.3 0.5 host 0.5\n" +
    flaser(181, 1.0, 0.1, 0.0, 0.0, "1.0") + "\n" +
    "NEFF 12.5\n"
    "ODOM 0.2 0 0.1 0 0 0 1.5 host 1.5\n" +
    flaser(181, 2.0, 0.3, 0.1, 0.05, "2.0") + "\n";

TEST(CarmenDatasetReaderTest, SensorsPayloadsAndGeometry) {
  CarmenReaderOptions o;
  o.file = writeLog("basic", kLog);
  auto r = openOk(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"flaser", "flaser_odom", "odom"}));
  EXPECT_EQ(r->geometry().max_range_m, 30.0);  // from PARAM robot_front_laser_max
  EXPECT_EQ(r->stats().skipped_by_tag.at("NEFF"), 1u);
  EXPECT_EQ(r->stats().skipped_by_tag.at("PARAM"), 1u);
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 6u);  // 2 odom + 2 x (scan + its odometry pose)
  EXPECT_EQ(all[0].sensor, "odom");
  EXPECT_EQ(all[1].sensor, "flaser_odom");  // odometry before the scan at one stamp
  EXPECT_EQ(all[2].sensor, "flaser");
  const auto odom = all[0].rawAs<io::NumericRecord>();
  ASSERT_TRUE(odom);
  EXPECT_EQ(*odom->get("tv"), 0.1);
  EXPECT_EQ(*odom->get("accel"), 0.3);
  const auto scan = all[2].rawAs<core::LaserScan>();
  ASSERT_TRUE(scan);
  ASSERT_EQ(scan->ranges.size(), 181u);
  // 181 beams over 180 degrees: both ends, 1 degree apart.
  EXPECT_NEAR(scan->start_angle, -M_PI / 2, 1e-15);
  EXPECT_NEAR(scan->angle_increment, M_PI / 180.0, 1e-15);
  EXPECT_NEAR(scan->angle(180), M_PI / 2, 1e-12);
  EXPECT_FLOAT_EQ(scan->ranges[3], 1.03f);
  ASSERT_TRUE(scan->odometry_pose && scan->laser_pose);
  EXPECT_DOUBLE_EQ(scan->laser_pose->x(), 0.1);
  EXPECT_EQ(all[2].stamp, core::Timestamp::fromSeconds(1.0));
  EXPECT_EQ(all[2].location.line, 4u);
}

TEST(CarmenDatasetReaderTest, EvenBeamCountsUseFovOverN) {
  io::CarmenLaserGeometry g;
  EXPECT_NEAR(g.incrementFor(180), M_PI / 180.0, 1e-15);  // Intel: 180 beams, 1 degree
  EXPECT_NEAR(g.incrementFor(361), M_PI / 360.0, 1e-15);  // CSAIL: 361 beams, 0.5 degree
  g.angle_increment_rad = 0.01;
  EXPECT_EQ(g.incrementFor(361), 0.01);
}

TEST(CarmenDatasetReaderTest, LazyLoadsFromTheLineAndGzipIsRead) {
  const fs::path plain = writeLog("lazy", kLog);
  const fs::path gz = plain.parent_path() / "lazy.log.gz";
  const fs::path bz2 = plain.parent_path() / "lazy.clf.bz2";
  omnimapper::testing::writeGzip(gz, kLog);
  omnimapper::testing::writeBzip2(bz2, kLog);
  for (const fs::path& file : {plain, gz, bz2}) {
    CarmenReaderOptions o;
    o.file = file;
    auto r = openOk(o);
    ASSERT_TRUE(r);
    core::ReaderOptions ro;
    ro.load_raw = false;
    ASSERT_TRUE(r->setOptions(ro).ok());
    auto e = r->next("flaser");
    ASSERT_TRUE(e.ok() && e->has_value());
    core::Element el = **e;
    EXPECT_FALSE(el.hasRaw());
    ASSERT_TRUE(r->load(el).ok());
    EXPECT_EQ(el.rawAs<core::LaserScan>()->ranges.size(), 181u);
  }
}

TEST(CarmenDatasetReaderTest, EqualStampsAreSpreadOrKeptAsDuplicates) {
  const std::string log = flaser(5, 1.0, 0, 0, 0, "10") + "\n" + flaser(5, 1.0, 0, 0, 0, "10") +
                          "\n" + flaser(5, 1.0, 0, 0, 0, "10") + "\n" +
                          flaser(5, 1.0, 0, 0, 0, "13") + "\n";
  CarmenReaderOptions o;
  o.file = writeLog("equal", log);
  o.sensors = {"flaser"};
  auto r = openOk(o);
  ASSERT_TRUE(r);
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1].stamp, core::Timestamp::fromSeconds(11.0));  // 10 + 1 * 3 / 3
  EXPECT_EQ(all[2].stamp, core::Timestamp::fromSeconds(12.0));
  EXPECT_EQ(r->stats().spread_stamps, 2u);
  o.stamps = io::CarmenStampPolicy::kKeep;
  EXPECT_THAT(openError(o), HasSubstr("equal.log:2: flaser stamp 10.000000000 repeats"));
  o.error_policy = io::OrderPolicy::kSkip;
  const auto skipped = omnimapper::testing::openAndDrain<CarmenReader>(o);
  EXPECT_EQ(skipped.stats.dropped_duplicates, 2u);
  EXPECT_EQ(skipped.elements.size(), 2u);
}

TEST(CarmenDatasetReaderTest, UnsortedStampsFailSkipOrReorder) {
  const std::string log = flaser(5, 1.0, 0, 0, 0, "1") + "\n" + flaser(5, 1.0, 0, 0, 0, "3") +
                          "\n" + flaser(5, 1.0, 0, 0, 0, "2") + "\n";
  CarmenReaderOptions o;
  o.file = writeLog("unsorted", log);
  o.sensors = {"flaser"};
  EXPECT_THAT(openError(o),
              HasSubstr("unsorted.log:3: flaser stamp 2.000000000 is before the previous one "
                        "(line 2); set error_policy to skip or reorder"));
  o.error_policy = io::OrderPolicy::kReorder;
  const auto reordered = omnimapper::testing::openAndDrain<CarmenReader>(o);
  ASSERT_EQ(reordered.elements.size(), 3u);
  EXPECT_EQ(reordered.elements[1].location.line, 3u);  // the stamp-2 scan, moved before line 2
  EXPECT_EQ(reordered.stats.reordered, 1u);
}

TEST(CarmenDatasetReaderTest, MalformedLinesNameFileLineAndLayout) {
  CarmenReaderOptions o;
  o.file = writeLog("short", "FLASER 3 1 2 0 0 0 0 0 0 1.0 host 1.0\n");
  EXPECT_THAT(openError(o), HasSubstr("short.log:1: FLASER with 3 readings expects 14 fields"));
  o.file = writeLog("nan", "ODOM 0 abc 0 0 0 0 1.0 host 1.0\n");
  EXPECT_THAT(openError(o),
              HasSubstr("nan.log:1: ODOM pose/velocity field 2 is 'abc', expected a finite number"));
  o.file = writeLog("stamp", "ODOM 0 0 0 0 0 0 1.0 host yesterday\n");
  EXPECT_THAT(openError(o), HasSubstr("stamp.log:1: ODOM logger_timestamp is 'yesterday'"));
  o.file = writeLog("empty", "# nothing\nNEFF 3\n");
  EXPECT_THAT(openError(o), HasSubstr("no ODOM, FLASER, RLASER, ROBOTLASER1 or RAWLASER1..4 message"));
  o.file = writeLog("missing", "") .parent_path() / "absent.log";
  EXPECT_THAT(openError(o), HasSubstr("absent.log"));
  // skip keeps the good lines and counts the bad one.
  o.file = writeLog("mixed", "ODOM 0 0 0 0 0 0 1.0 host 1.0\nODOM 1 2\nODOM 0 0 0 0 0 0 2.0 host 2.0\n");
  o.error_policy = io::OrderPolicy::kSkip;
  const auto skipped = omnimapper::testing::openAndDrain<CarmenReader>(o);
  EXPECT_EQ(skipped.stats.malformed_skipped, 1u);
  EXPECT_EQ(skipped.elements.size(), 2u);
}

TEST(CarmenDatasetReaderTest, UnknownSensorAndBadParametersAreErrors) {
  CarmenReaderOptions o;
  o.file = writeLog("sensors", kLog);
  o.sensors = {"laser"};
  EXPECT_THAT(openError(o), HasSubstr("sensor 'laser' is not in sensors.log (it has: flaser, "
                                      "flaser_odom, odom)"));
  core::PluginRegistry registry;
  ASSERT_TRUE(registerCarmenReader(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", o.file.string());
  p.set("stamps", "smear", 7);
  EXPECT_THAT(errorOf(registry.createDatasetReader("carmen", "dataset", p)),
              HasSubstr("dataset.params.stamps (line 7): 'smear', expected spread or keep"));
  core::ParameterMap typo("dataset.params");
  typo.set("path", o.file.string());
  typo.set("max_rang", 3.0, 8);
  EXPECT_THAT(registry.createDatasetReader("carmen", "dataset", typo).error(),
              HasSubstr("max_rang"));
}

// odometry_repeats: drop. A run of repeated readings between two motions is
// a stale logger (raw MIT CSAIL) when it ends in a jump, and leaves the
// flaser_odom stream, its scans lose their odometry pose; a run at rest (no
// motion into it) or one ended by a single encoder tick stays, as does
// everything under keep (the default).
TEST(CarmenDatasetReaderTest, StaleOdometryRepeatsAreDroppedAndRestIsKept) {
  std::string log;
  const auto scan = [&](double x, double th, double t) {
    char stamp[32];
    std::snprintf(stamp, sizeof stamp, "%.1f", t);
    log += flaser(181, 1.0 + t, x, 0.0, th, stamp) + "\n";
  };
  scan(0.0, 0.0, 1.0);
  scan(0.2, 0.1, 2.0);  // moving
  scan(0.2, 0.1, 3.0);  // stale: a repeat ...
  scan(0.2, 0.1, 4.0);  // ... and another
  scan(0.6, 0.3, 5.0);  // ... then a jump: the odometry moved on
  scan(0.6, 0.3, 6.0);  // at rest: repeats ...
  scan(0.6, 0.3, 7.0);
  scan(0.6, 0.3, 8.0);  // ... while the robot stands (no motion out of it yet)
  scan(0.6 + 1e-4, 0.3, 9.0);  // a step below 5 mm: still at rest
  scan(0.7, 0.3, 10.0);         // moving slowly ...
  scan(0.7, 0.3, 11.0);         // ... a repeat ...
  scan(0.702, 0.3, 12.0);       // ... and one encoder tick (2 mm): no jump, kept
  CarmenReaderOptions o;
  o.file = writeLog("repeats", log);
  const auto count = [](const std::vector<core::Element>& es, const std::string& sensor) {
    return std::count_if(es.begin(), es.end(),
                         [&](const core::Element& e) { return e.sensor == sensor; });
  };
  auto keep = omnimapper::testing::openAndDrain<CarmenReader>(o);
  EXPECT_EQ(count(keep.elements, "flaser_odom"), 12);
  EXPECT_EQ(keep.stats.odometry_repeats_dropped, 0u);

  o.drop_odometry_repeats = true;
  auto drop = omnimapper::testing::openAndDrain<CarmenReader>(o);
  EXPECT_EQ(drop.stats.odometry_repeats_dropped, 2u);
  EXPECT_EQ(count(drop.elements, "flaser"), 12);
  std::vector<double> odom_stamps, scans_without_odometry;
  for (const core::Element& e : drop.elements) {
    if (e.sensor == "flaser_odom") odom_stamps.push_back(e.stamp.toSeconds());
    if (e.sensor == "flaser" && !e.rawAs<core::LaserScan>()->odometry_pose) {
      scans_without_odometry.push_back(e.stamp.toSeconds());
    }
  }
  EXPECT_EQ(odom_stamps,
            (std::vector<double>{1.0, 2.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0, 11.0, 12.0}));
  EXPECT_EQ(scans_without_odometry, (std::vector<double>{3.0, 4.0}));

  // The parameter, and a bad value named by its key and line.
  core::PluginRegistry registry;
  ASSERT_TRUE(registerCarmenReader(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", o.file.string());
  p.set("odometry_repeats", "drop", 3);
  auto r = registry.createDatasetReader("carmen", "dataset", p);
  ASSERT_TRUE(r.ok()) << r.error();
  std::size_t odometry = 0;
  while (true) {
    auto e = (*r)->next();
    ASSERT_TRUE(e.ok());
    if (!e->has_value()) break;
    odometry += (**e).sensor == "flaser_odom" ? 1 : 0;
  }
  EXPECT_EQ(odometry, 10u);
  p.set("odometry_repeats", "skip", 4);
  EXPECT_THAT(errorOf(registry.createDatasetReader("carmen", "dataset", p)),
              HasSubstr("dataset.params.odometry_repeats (line 4): 'skip', expected keep or drop"));
}

TEST(CarmenLogTest, FormatThenParseGivesTheMessageBack) {
  const io::CarmenLaserGeometry g;
  for (const std::string& line :
       {std::string("ODOM 1.5 -2.25 0.125 0.5 0.25 0 12.345678 robot 12.345679"), flaser(4, 1.0, 1, 2, 0.5, "3.5"),
        std::string("ROBOTLASER1 0 -1.5708 3.14159 0.0174533 50 0.01 0 3 1 2 3 0 1 2 0.1 1 2 0.1 0 0 1 1 0 7.25 host 7.25"),
        std::string("RAWLASER2 0 -1.5708 3.14159 0.0174533 50 0.01 0 3 1 2 3 2 7 8 9.5 host 9.25"),
        std::string("PARAM robot_frontlaser_offset 0.0 nohost 0")}) {
    auto m = io::parseCarmenLine(line, g, "x: ");
    ASSERT_TRUE(m.ok()) << m.error();
    auto again = io::parseCarmenLine(io::formatCarmenLine(*m), g, "y: ");
    ASSERT_TRUE(again.ok()) << again.error();
    EXPECT_EQ(again->tag, m->tag);
    EXPECT_EQ(again->stamp, m->stamp);
    EXPECT_EQ(again->ipc_stamp, m->ipc_stamp);
    EXPECT_EQ(again->remissions, m->remissions);
    EXPECT_EQ(again->scan.ranges, m->scan.ranges);
    EXPECT_NEAR(again->odom.x(), m->odom.x(), 1e-8);
    EXPECT_NEAR(again->laser_pose.theta(), m->laser_pose.theta(), 1e-8);
  }
}

// Issue 13: the relations of the Radish logs use the ipc clock; the logger
// clock (the last field) starts at 0 and is 70.18 s behind in raw ACES.
const std::string kTwoClocks =
    "ODOM 0 0 0 0 0 0 70.5 host 0.5\n"
    "FLASER 3 1 2 3 0.1 0 0 0.1 0 0 71.0 host 1.0\n"
    "ROBOTLASER1 0 -1.5708 3.14159 0.0174533 50 0.01 0 3 1 2 3 0 1 2 0.1 1.5 2 0.1 0 0 1 1 0 "
    "71.5 host 1.5\n"
    "RAWLASER1 0 -1.5 3.0 0.5 20 0.01 0 7 1 2 3 4 5 6 25 0 72.0 host 2.0\n";

TEST(CarmenDatasetReaderTest, IpcStampIsTheDefaultLoggerAnOption) {
  CarmenReaderOptions o;
  o.file = writeLog("clocks", kTwoClocks);
  auto ipc = omnimapper::testing::openAndDrain<CarmenReader>(o);
  ASSERT_EQ(ipc.elements.size(), 6u);  // odom, flaser + _odom, robotlaser1 + _odom, rawlaser1
  EXPECT_EQ(ipc.elements.front().stamp, core::Timestamp::fromSeconds(70.5));
  EXPECT_EQ(ipc.elements.back().stamp, core::Timestamp::fromSeconds(72.0));
  o.stamp_source = CarmenStampSource::kLogger;
  auto logger = omnimapper::testing::openAndDrain<CarmenReader>(o);
  ASSERT_EQ(logger.elements.size(), 6u);
  EXPECT_EQ(logger.elements.front().stamp, core::Timestamp::fromSeconds(0.5));
  EXPECT_EQ(logger.elements.back().stamp, core::Timestamp::fromSeconds(2.0));
  // Two clocks: under ipc stamps the log is not its own ground truth (its
  // trajectory reads with logger stamps); under logger stamps it is.
  CarmenReaderOptions ipc_options;
  ipc_options.file = o.file;
  auto on_ipc = openOk(ipc_options);
  ASSERT_TRUE(on_ipc);
  EXPECT_FALSE(on_ipc->groundTruthPath());
  auto on_logger = openOk(o);
  ASSERT_TRUE(on_logger);
  EXPECT_EQ(on_logger->groundTruthPath(), o.file);
  CarmenReaderOptions same;
  same.file = writeLog("oneclock", kLog);  // ipc == logger, as in the corrected logs
  auto one = openOk(same);
  ASSERT_TRUE(one);
  EXPECT_EQ(one->groundTruthPath(), same.file);

  // The parameter, and a bad value named by its key and line.
  core::PluginRegistry registry;
  ASSERT_TRUE(registerCarmenReader(registry).ok());
  core::ParameterMap p("dataset.params");
  p.set("path", o.file.string());
  p.set("stamp", "logger", 3);
  auto r = registry.createDatasetReader("carmen", "dataset", p);
  ASSERT_TRUE(r.ok()) << r.error();
  auto first = (*r)->next();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((**first).stamp, core::Timestamp::fromSeconds(0.5));
  p.set("stamp", "gps", 4);
  EXPECT_THAT(errorOf(registry.createDatasetReader("carmen", "dataset", p)),
              HasSubstr("dataset.params.stamp (line 4): 'gps', expected ipc or logger"));
  // A bad ipc stamp is named like a bad logger stamp.
  o.file = writeLog("badipc", "ODOM 0 0 0 0 0 0 soon host 1.0\n");
  EXPECT_THAT(openError(o), HasSubstr("badipc.log:1: ODOM ipc_timestamp is 'soon'"));
}

TEST(CarmenDatasetReaderTest, RobotLaserAndRawLaserCarryTheirOwnGeometry) {
  CarmenReaderOptions o;
  o.file = writeLog("lasers", kTwoClocks);
  auto r = openOk(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"flaser", "flaser_odom", "odom", "rawlaser1",
                                                    "robotlaser1", "robotlaser1_odom"}));
  const auto all = drain(*r);
  const core::Element* robot = nullptr;
  const core::Element* raw = nullptr;
  const core::Element* robot_odom = nullptr;
  for (const core::Element& e : all) {
    if (e.sensor == "robotlaser1") robot = &e;
    if (e.sensor == "rawlaser1") raw = &e;
    if (e.sensor == "robotlaser1_odom") robot_odom = &e;
  }
  ASSERT_TRUE(robot && raw && robot_odom);
  const auto rs = robot->rawAs<core::LaserScan>();
  ASSERT_TRUE(rs);
  EXPECT_EQ(rs->ranges, (std::vector<float>{1, 2, 3}));
  EXPECT_NEAR(rs->start_angle, -1.5708, 1e-12);
  EXPECT_NEAR(rs->angle_increment, 0.0174533, 1e-12);
  EXPECT_EQ(rs->max_range, 50.0);
  ASSERT_TRUE(rs->laser_pose && rs->odometry_pose);
  EXPECT_DOUBLE_EQ(rs->laser_pose->x(), 1.0);   // laser_x
  EXPECT_DOUBLE_EQ(rs->odometry_pose->x(), 1.5);  // robot_x
  const auto ro = robot_odom->rawAs<io::NumericRecord>();
  ASSERT_TRUE(ro);
  EXPECT_EQ(*ro->get("x"), 1.5);
  const auto ws = raw->rawAs<core::LaserScan>();
  ASSERT_TRUE(ws);
  EXPECT_EQ(ws->ranges, (std::vector<float>{1, 2, 3, 4, 5, 6, 25}));
  EXPECT_NEAR(ws->start_angle, -1.5, 1e-12);
  EXPECT_NEAR(ws->angle_increment, 0.5, 1e-12);
  EXPECT_EQ(ws->max_range, 20.0);
  EXPECT_FALSE(ws->valid(6));  // 25 m is beyond its own 20 m max range
  EXPECT_FALSE(ws->laser_pose || ws->odometry_pose);

  // Layout errors name the line and the layout.
  o.file = writeLog("rawshort", "RAWLASER1 0 -1.5 3.0 0.5 20 0.01 0 3 1 2 3 0 72.0 host\n");
  EXPECT_THAT(openError(o), HasSubstr("rawshort.log:1: RAWLASER1 with 3 readings and 0 "
                                      "remissions expects 16 fields"));
}

}  // namespace
}  // namespace omnimapper::plugins
