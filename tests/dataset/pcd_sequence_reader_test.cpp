// plugins::PcdSequenceReader and readPcdFile on PCDs written here with PCL in
// all three encodings: exact values, organised clouds with NaNs, intensity and
// colour, stamps from names / pose log / rate, the pose sensor, lazy vs eager
// loading, the time window, and the input errors with the file they name.
#include "omnimapper/plugins/pcd_sequence_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "omnimapper/io/numeric_record.h"
#include "test_data.h"

#include "reader_test_util.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

enum class Encoding { kAscii, kBinary, kCompressed };

// Values with few binary digits, so that PCL's 8-digit ASCII output is exact.
pcl::PointCloud<pcl::PointXYZI> smallCloud(int k) {
  pcl::PointCloud<pcl::PointXYZI> c;
  for (int i = 0; i < 5; ++i) {
    pcl::PointXYZI p;
    p.x = 0.5f * i + k;
    p.y = -1.25f * i;
    p.z = 3.75f + 0.125f * k;
    p.intensity = 10.0f * i + 0.5f;
    c.push_back(p);
  }
  return c;
}

template <typename Cloud>
void save(const fs::path& path, const Cloud& cloud, Encoding e) {
  int rc = -1;
  switch (e) {
    case Encoding::kAscii:
      rc = pcl::io::savePCDFileASCII(path.string(), cloud);
      break;
    case Encoding::kBinary:
      rc = pcl::io::savePCDFileBinary(path.string(), cloud);
      break;
    case Encoding::kCompressed:
      rc = pcl::io::savePCDFileBinaryCompressed(path.string(), cloud);
      break;
  }
  ASSERT_EQ(rc, 0) << path;
}

using omnimapper::testing::drain;

constexpr auto open = omnimapper::testing::openReader<PcdSequenceReader, PcdSequenceOptions>;
constexpr auto openError =
    omnimapper::testing::openReaderError<PcdSequenceReader, PcdSequenceOptions>;

TEST(PcdSequenceReaderTest, EveryEncodingReadsBackExactly) {
  const auto dir = omnimapper::testing::scratchDir("pcd_encodings");
  const std::pair<const char*, Encoding> cases[] = {{"ascii.pcd", Encoding::kAscii},
                                                    {"binary.pcd", Encoding::kBinary},
                                                    {"compressed.pcd", Encoding::kCompressed}};
  for (const auto& [name, encoding] : cases) {
    SCOPED_TRACE(name);
    const auto cloud = smallCloud(2);
    save(dir / name, cloud, encoding);
    auto read = readPcdFile(dir / name);
    ASSERT_TRUE(read.ok()) << read.error();
    const core::PointCloud& c = **read;
    ASSERT_EQ(c.size(), 5u);
    EXPECT_EQ(c.width, 5u);
    EXPECT_EQ(c.height, 1u);
    EXPECT_FALSE(c.organized());
    ASSERT_TRUE(c.hasIntensity());
    EXPECT_FALSE(c.hasColor());
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_EQ(c.points[i], Eigen::Vector3f(cloud[i].x, cloud[i].y, cloud[i].z));
      EXPECT_EQ(c.intensity[i], cloud[i].intensity);
    }
  }
}

TEST(PcdSequenceReaderTest, OrganisedColourCloudKeepsItsNans) {
  const auto dir = omnimapper::testing::scratchDir("pcd_organised");
  pcl::PointCloud<pcl::PointXYZRGBA> cloud(4, 3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (std::uint32_t v = 0; v < 3; ++v) {
    for (std::uint32_t u = 0; u < 4; ++u) {
      auto& p = cloud.at(u, v);
      const bool invalid = (u + v) % 3 == 0;
      p.x = invalid ? nan : 0.25f * u;
      p.y = invalid ? nan : 0.5f * v;
      p.z = invalid ? nan : 2.0f;
      p.r = static_cast<std::uint8_t>(10 * u);
      p.g = static_cast<std::uint8_t>(20 * v);
      p.b = 7;
      p.a = 255;
    }
  }
  cloud.is_dense = false;
  for (Encoding e : {Encoding::kAscii, Encoding::kBinary, Encoding::kCompressed}) {
    save(dir / "c.pcd", cloud, e);
    auto read = readPcdFile(dir / "c.pcd");
    ASSERT_TRUE(read.ok()) << read.error();
    const core::PointCloud& c = **read;
    EXPECT_TRUE(c.organized());
    ASSERT_EQ(c.width, 4u);
    ASSERT_EQ(c.height, 3u);
    ASSERT_TRUE(c.hasColor());
    EXPECT_FALSE(c.hasIntensity());
    for (std::uint32_t v = 0; v < 3; ++v) {
      for (std::uint32_t u = 0; u < 4; ++u) {
        const std::size_t i = v * 4 + u;
        if ((u + v) % 3 == 0) {
          EXPECT_TRUE(std::isnan(c.points[i].x()) && std::isnan(c.points[i].z())) << i;
        } else {
          EXPECT_EQ(c.points[i], Eigen::Vector3f(0.25f * u, 0.5f * v, 2.0f)) << i;
        }
        EXPECT_EQ(c.rgb[i], ((10 * u) << 16) | ((20 * v) << 8) | 7u) << i;
      }
    }
  }
}

TEST(PcdSequenceReaderTest, StampsFromFileNames) {
  EXPECT_EQ(stampFromPcdName("1234.567"), Timestamp(1234567000000LL));
  EXPECT_EQ(stampFromPcdName("1316614"), Timestamp(1316614000000000LL));
  EXPECT_EQ(stampFromPcdName("1316614000123456789"), Timestamp(1316614000123456789LL));
  EXPECT_EQ(stampFromPcdName("scan_12.5"), Timestamp(12500000000LL));
  // 2012-12-14T14:22:55 UTC is 1355494975 s after the epoch.
  EXPECT_EQ(stampFromPcdName("frame_20121214T142255.814212"), Timestamp(1355494975814212000LL));
  EXPECT_EQ(stampFromPcdName("20000101T000000"), Timestamp(946684800000000000LL));
  EXPECT_FALSE(stampFromPcdName("frame_20121314T142255.814212"));  // month 13
  EXPECT_FALSE(stampFromPcdName("bunny"));
  EXPECT_FALSE(stampFromPcdName("12.5.3"));
}

TEST(PcdSequenceReaderTest, SequenceWithStampsFromNamesLazyAndWindowed) {
  const auto dir = omnimapper::testing::scratchDir("pcd_names");
  save(dir / "100.5.pcd", smallCloud(0), Encoding::kAscii);
  save(dir / "101.0.pcd", smallCloud(1), Encoding::kBinary);
  save(dir / "101.5.pcd", smallCloud(2), Encoding::kCompressed);
  testing::writeFile(dir / "notes.txt", "not a cloud");
  PcdSequenceOptions o;
  o.folder = dir;
  auto r = open(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), std::vector<std::string>{"lidar"});
  EXPECT_EQ(r->stats().stamp_source, "names");
  EXPECT_EQ(r->extent()->elements, 3u);
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(all[i].sensor, "lidar");
    EXPECT_EQ(all[i].stamp, Timestamp(100500000000LL + 500000000LL * static_cast<std::int64_t>(i)));
    auto c = all[i].rawAs<core::PointCloud>();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->points[1].x(), 0.5f + static_cast<float>(i));
  }

  auto lazy = open(o);
  core::ReaderOptions ro =
      omnimapper::testing::timeWindow(Timestamp(100600000000LL), Timestamp(102000000000LL));
  ro.load_raw = false;
  ASSERT_TRUE(lazy->setOptions(ro).ok());
  auto first = lazy->next();
  ASSERT_TRUE(first.ok() && first->has_value());
  core::Element e = **first;
  EXPECT_EQ(e.id, 1u);
  EXPECT_FALSE(e.hasRaw());
  ASSERT_TRUE(lazy->load(e).ok());
  EXPECT_EQ(e.rawAs<core::PointCloud>()->points, all[1].rawAs<core::PointCloud>()->points);
  auto second = lazy->next();
  ASSERT_TRUE(second.ok() && second->has_value());
  EXPECT_EQ((*second)->stamp, Timestamp(101500000000LL));
  auto end = lazy->next();
  ASSERT_TRUE(end.ok());
  EXPECT_FALSE(end->has_value());
}

TEST(PcdSequenceReaderTest, PoseLogGivesStampsAndAnOdometrySensor) {
  const auto dir = omnimapper::testing::scratchDir("pcd_poses");
  for (const char* name : {"a.pcd", "b.pcd", "c.pcd"}) {
    save(dir / name, smallCloud(0), Encoding::kBinary);
  }
  testing::writeFile(dir / "poses.txt",
                     "# timestamp x y z qx qy qz qw\n10.0 0 0 0 0 0 0 1\n10.1 1 0 0 0 0 0 1\n"
                     "10.2 2 0.5 0 0 0 0.70710678118654752 0.70710678118654752\n");
  PcdSequenceOptions o;
  o.folder = dir;
  o.poses = "poses.txt";
  auto r = open(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->stats().stamp_source, "poses");
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"lidar", "pose"}));
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 6u);
  // Equal stamps: the cloud first, then its pose.
  EXPECT_EQ(all[0].sensor, "lidar");
  EXPECT_EQ(all[1].sensor, "pose");
  EXPECT_EQ(all[4].stamp, Timestamp(10200000000LL));
  EXPECT_THAT(all[4].location.path, HasSubstr("c.pcd"));
  auto rec = all[5].rawAs<io::NumericRecord>();
  ASSERT_TRUE(rec);
  EXPECT_EQ(rec->columns(), (std::vector<std::string>{"x", "y", "z", "qx", "qy", "qz", "qw"}));
  EXPECT_DOUBLE_EQ(*rec->get("x"), 2.0);
  EXPECT_DOUBLE_EQ(*rec->get("y"), 0.5);
  EXPECT_NEAR(*rec->get("qz"), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(*rec->get("qw"), std::sqrt(0.5), 1e-12);
  EXPECT_EQ(r->poses().size(), 3u);
  auto p1 = r->next("pose");  // next() ran to the end, next(sensor) has its own cursor
  ASSERT_TRUE(p1.ok() && p1->has_value());
  EXPECT_EQ((*p1)->id, 1u);

  // Matched by stamp: the files need their own stamps (here: the rate).
  o.pose_match = PcdSequenceOptions::PoseMatch::kStamp;
  EXPECT_THAT(openError(o), HasSubstr("a.pcd: no timestamp in the file name"));
  o.rate = 10.0;
  auto s = open(o);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->stats().stamp_source, "rate");
  EXPECT_EQ(s->stats().files_without_pose, 3u);  // files at 0, 0.1, 0.2 s; poses at 10 s
  const auto rated = drain(*s);
  ASSERT_EQ(rated.size(), 6u);
  EXPECT_EQ(rated[1].stamp, Timestamp(100000000LL));
  EXPECT_EQ(rated[3].sensor, "pose");
}

TEST(PcdSequenceReaderTest, PoseLogErrorsNameFileAndLine) {
  const auto dir = omnimapper::testing::scratchDir("pcd_pose_errors");
  save(dir / "a.pcd", smallCloud(0), Encoding::kAscii);
  save(dir / "b.pcd", smallCloud(1), Encoding::kAscii);
  PcdSequenceOptions o;
  o.folder = dir;
  o.poses = dir / "poses.txt";
  testing::writeFile(dir / "poses.txt", "1.0 0 0 0 0 0 0 1\n");
  EXPECT_THAT(openError(o), HasSubstr("poses.txt has 1 poses but '" + dir.string() +
                                      "' has 2 .pcd files; pose_match order needs one line per "
                                      "file"));
  testing::writeFile(dir / "poses.txt", "1.0 0 0 0 0 0 0 1\n2.0 0 0 0 0 0 1\n");
  EXPECT_THAT(openError(o), HasSubstr("poses.txt:2: TUM expects 8 numbers"));
  o.poses = "missing.txt";
  EXPECT_THAT(openError(o), HasSubstr("missing.txt' does not exist"));
}

TEST(PcdSequenceReaderTest, NonMonotonicNameStampsUnderEachPolicy) {
  const auto dir = omnimapper::testing::scratchDir("pcd_order");
  // Byte order: 10.pcd, 11.pcd, 9.pcd.
  save(dir / "10.pcd", smallCloud(10), Encoding::kAscii);
  save(dir / "9.pcd", smallCloud(9), Encoding::kAscii);
  save(dir / "11.pcd", smallCloud(11), Encoding::kAscii);
  PcdSequenceOptions o;
  o.folder = dir;
  EXPECT_THAT(openError(o), HasSubstr("pcd_sequence: 9.pcd: timestamp 9.000000000 s is before "
                                      "the one of 11.pcd (11.000000000 s)"));
  o.error_policy = io::OrderPolicy::kSkip;
  auto skip = open(o);
  ASSERT_TRUE(skip);
  EXPECT_EQ(skip->stats().dropped_unsorted, 1u);
  EXPECT_EQ(skip->extent()->elements, 2u);
  o.error_policy = io::OrderPolicy::kReorder;
  auto re = open(o);
  ASSERT_TRUE(re);
  EXPECT_EQ(re->stats().reordered, 3u);
  const auto all = drain(*re);
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].stamp, Timestamp(9000000000LL));
  EXPECT_EQ(all[0].rawAs<core::PointCloud>()->points[0].x(), 9.0f);
  EXPECT_EQ(all[2].stamp, Timestamp(11000000000LL));
}

TEST(PcdSequenceReaderTest, BadFoldersAndFilesAreNamed) {
  PcdSequenceOptions o;
  o.folder = "/nonexistent/clouds";
  EXPECT_THAT(openError(o), HasSubstr("dataset folder '/nonexistent/clouds' does not exist"));
  o.folder = omnimapper::testing::scratchDir("pcd_empty");
  testing::writeFile(o.folder / "readme.txt", "no clouds here");
  EXPECT_THAT(openError(o), HasSubstr("no .pcd files in '" + o.folder.string() + "'"));

  const auto dir = omnimapper::testing::scratchDir("pcd_corrupt");
  testing::writeFile(dir / "1.0.pcd", "this is not a point cloud\n");
  o.folder = dir;
  const std::string corrupt = openError(o);
  EXPECT_THAT(corrupt, HasSubstr("pcd_sequence: 1.0.pcd: cannot read the PCD header: "));
  EXPECT_THAT(corrupt, HasSubstr("pcl::PCDReader"));  // PCL's own reason follows

  const auto noxyz = omnimapper::testing::scratchDir("pcd_noxyz");
  testing::writeFile(noxyz / "1.0.pcd",
                     "VERSION .7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\n"
                     "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\nDATA ascii\n1 2\n");
  o.folder = noxyz;
  EXPECT_THAT(openError(o), HasSubstr("1.0.pcd: the cloud has no x, y, z fields (fields: a b)"));

  // A binary file cut short: the header is fine, so the error comes at load.
  const auto cut = omnimapper::testing::scratchDir("pcd_truncated");
  save(cut / "1.0.pcd", smallCloud(0), Encoding::kBinary);
  fs::resize_file(cut / "1.0.pcd", fs::file_size(cut / "1.0.pcd") - 30);
  o.folder = cut;
  auto r = open(o);
  ASSERT_TRUE(r);
  EXPECT_THAT(testing::errorOf(r->next()),
              HasSubstr("pcd_sequence: 1.0.pcd: cannot read the PCD file"));
}

// Found by scripts/fuzz.sh (tests/fuzz/regressions/pcd_sequence/): a header
// without TYPE lines makes PCL take every field as a 4-byte float while the
// SIZE lines lay them out one byte apart, so a value read ran past the point
// (and past the data, at the last point: a heap overflow under ASan).
TEST(PcdSequenceReaderTest, AFieldThatDoesNotFitThePointIsAnError) {
  const auto dir = omnimapper::testing::scratchDir("pcd_field_overflow");
  testing::writeFile(dir / "1.0.pcd",
                     std::string("VERSION .7\nFIELDS x y z\nSIZE 1 1 1\nWIDTH 2\n"
                                 "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA binary\n") +
                         std::string(6, '\x01'));
  PcdSequenceOptions o;
  o.folder = dir;
  auto r = open(o);
  ASSERT_TRUE(r);
  EXPECT_THAT(testing::errorOf(r->next()),
              HasSubstr("1.0.pcd: field 'x' (4 bytes at offset 0) does not fit the point's 3 "
                        "bytes: the header's SIZE and TYPE lines disagree"));
}

// Found by scripts/fuzz.sh 600 (tests/fuzz/regressions/pcd_sequence/oom-*):
// PCL's header reader multiplies SIZE into the point buffer it allocates, so
// a 47-digit SIZE in a 200-byte file ran the reader out of memory when the
// folder was opened, before any point was read.
TEST(PcdSequenceReaderTest, AnAbsurdFieldSizeIsAnErrorBeforePclAllocates) {
  const auto dir = omnimapper::testing::scratchDir("pcd_absurd_size");
  testing::writeFile(dir / "1.0.pcd",
                     "VERSION .7\nFIELDS x y z\nSIZE 4 66666666666666666666666666666666666666666666664 "
                     "4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
                     "POINTS 2\nDATA ascii\n1 2 3\n4 5 6\n");
  PcdSequenceOptions o;
  o.folder = dir;
  EXPECT_THAT(openError(o),
              HasSubstr("pcd_sequence: 1.0.pcd: line 3: SIZE 6.66667e+46 is not 1, 2, 4 or 8 bytes"));
}

// Found by scripts/fuzz.sh (oom-0934...): a header without a DATA line
// escaped the point-count check, and PCL allocated 360 million points.
TEST(PcdSequenceReaderTest, AHugePointCountWithoutADataLineIsAnError) {
  const auto dir = omnimapper::testing::scratchDir("pcd_no_data_line");
  testing::writeFile(dir / "1.0.pcd",
                     "VERSION .7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 30\n"
                     "HEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 360166568 1 2\n1 2 3\n");
  PcdSequenceOptions o;
  o.folder = dir;
  EXPECT_THAT(openError(o), HasSubstr("1.0.pcd: the header declares 360166568 points (no DATA "
                                      "line, at least"));
}

TEST(PcdSequenceReaderTest, RegistryParameters) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerPcdSequenceReader(registry).ok());
  const auto dir = omnimapper::testing::scratchDir("pcd_registry");
  save(dir / "a.pcd", smallCloud(0), Encoding::kAscii);
  save(dir / "b.pcd", smallCloud(1), Encoding::kAscii);
  core::ParameterMap p("dataset.params");
  p.set("path", dir.string());
  p.set("sensor", "velodyne");
  p.set("rate", 4, 3);
  p.set("error_policy", "fail");
  auto made = registry.createDatasetReader("pcd_sequence", "dataset", p);
  ASSERT_TRUE(made.ok()) << made.error();
  EXPECT_EQ((*made)->sensors(), std::vector<std::string>{"velodyne"});
  auto e0 = (*made)->next();
  auto e1 = (*made)->next();
  ASSERT_TRUE(e1.ok() && e1->has_value());
  EXPECT_EQ((*e1)->stamp, Timestamp(250000000LL));
  p.set("stamp_source", "names", 4);
  EXPECT_THAT(testing::errorOf(registry.createDatasetReader("pcd_sequence", "dataset", p)),
              HasSubstr("a.pcd: no timestamp in the file name"));
  p.set("pose_match", "nearest", 5);
  EXPECT_THAT(testing::errorOf(registry.createDatasetReader("pcd_sequence", "dataset", p)),
              HasSubstr("dataset.params.pose_match (line 5): 'nearest' is not one"));
}

}  // namespace
}  // namespace omnimapper::plugins
