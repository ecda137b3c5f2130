// The carmen reader on the real Radish corrected logs (Intel, MIT CSAIL):
// counts, the known out-of-order scans, the 6-digit CSAIL stamps, PARAM max range.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "omnimapper/plugins/carmen_reader.h"
#include "reader_test_util.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr auto openOk = omnimapper::testing::openReader<CarmenReader, CarmenReaderOptions>;
constexpr auto openError = omnimapper::testing::openReaderError<CarmenReader, CarmenReaderOptions>;

TEST(CarmenDatasetTest, ReadsTheRadishLogs) {
  const fs::path intel =
      omnimapper::testing::dataPath("laser2d/radish_corrected/intel-corrected.log.gz");
  const fs::path csail =
      omnimapper::testing::dataPath("laser2d/radish_corrected/csail-corrected.log.gz");
  if (!fs::exists(intel) || !fs::exists(csail)) GTEST_SKIP() << "no Radish logs (OMNIMAPPER_DATA)";
  CarmenReaderOptions o;
  o.file = intel;
  EXPECT_THAT(openError(o), HasSubstr("intel-corrected.log.gz:5647: flaser stamp"));
  o.error_policy = io::OrderPolicy::kReorder;
  o.sensors = {"flaser"};
  auto r = openOk(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->extent()->elements, 910u);  // all 910 FLASER scans, 4 of them moved
  EXPECT_EQ(r->stats().reordered, 1u);
  auto first = r->next();
  ASSERT_TRUE(first.ok() && first->has_value());
  EXPECT_EQ((**first).rawAs<core::LaserScan>()->ranges.size(), 180u);
  o.file = csail;
  auto c = openOk(o);
  ASSERT_TRUE(c);
  EXPECT_EQ(c->extent()->elements, 406u);
  EXPECT_GT(c->stats().spread_stamps, 300u);  // stamps printed with 6 significant digits
  EXPECT_EQ(c->geometry().max_range_m, 50.0);  // PARAM robot_front_laser_max
}

// The raw (uncorrected) Radish ACES log as MOLA's test data ships it, bzip2-compressed:
// read through io::LineSource, every FLASER scan indexed.
TEST(CarmenDatasetTest, ReadsTheBzip2RawAcesLog) {
  const fs::path aces = omnimapper::testing::dataPath("laser2d/radish_raw/aces.clf.bz2");
  if (!fs::exists(aces)) GTEST_SKIP() << "no raw Radish logs (OMNIMAPPER_DATA)";
  CarmenReaderOptions o;
  o.file = aces;
  o.sensors = {"flaser"};
  auto r = openOk(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->extent()->elements, 7374u);
  EXPECT_EQ(r->stats().malformed_skipped, 0u);
  std::size_t scans = 0;
  while (true) {
    auto e = r->next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!e->has_value()) break;
    const auto scan = (**e).rawAs<core::LaserScan>();
    ASSERT_TRUE(scan);
    EXPECT_FALSE(scan->ranges.empty());
    ++scans;
  }
  EXPECT_EQ(scans, 7374u);
}

}  // namespace
}  // namespace omnimapper::plugins
