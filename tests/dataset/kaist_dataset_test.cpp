// The kaist reader on a real KAIST Urban sequence, when one is installed at
// OMNIMAPPER_DATA/kaist/<seq> (the project has none: see
// shared/data/kaist/FORMAT.md). Set OMNIMAPPER_KAIST_SEQUENCE to pick one
// (default urban08); without it the test is skipped.
#include <gtest/gtest.h>

#include <cstdlib>

#include "omnimapper/io/trajectory_file.h"
#include "omnimapper/plugins/kaist_reader.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

TEST(KaistDatasetTest, ReadsARealSequence) {
  const char* env = std::getenv("OMNIMAPPER_KAIST_SEQUENCE");
  const std::string seq = env != nullptr && *env != '\0' ? env : "urban08";
  const auto root = testing::dataPath("kaist/" + seq);
  if (!std::filesystem::is_directory(root / "sensor_data")) {
    GTEST_SKIP() << "no KAIST sequence at " << root.string();
  }
  KaistOptions o;
  o.folder = root;
  o.sensors = {"encoder", "gps", "vrs_gps", "imu"};
  auto reader = KaistReader::open(o);
  ASSERT_TRUE(reader.ok()) << reader.error();
  core::ReaderOptions ro;
  ro.load_raw = true;
  ASSERT_TRUE((*reader)->setOptions(ro).ok());
  std::size_t n = 0;
  core::Timestamp last;
  while (n < 20000) {
    auto e = (*reader)->next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!e->has_value()) break;
    ASSERT_TRUE((**e).hasRaw());
    if (n > 0) {
      EXPECT_LE(last, (**e).stamp);
    }
    last = (**e).stamp;
    ++n;
  }
  EXPECT_GT(n, 0u);
  ASSERT_TRUE((*reader)->encoderParameters().has_value());
  if (auto gt = (*reader)->groundTruthPath()) {
    auto traj = io::readTrajectory(*gt);
    ASSERT_TRUE(traj.ok()) << traj.error();
    EXPECT_GT(traj->size(), 100u);
  }
}

}  // namespace
}  // namespace omnimapper::plugins
