// plugins::TumRgbdReader on small TUM layouts written here with OpenCV:
// associate.py's greedy association with a gap, depth in metres with NaN for
// 0, colour in RGB order, intrinsics (built-in, detected, explicit) and the
// back-projected cloud, the accelerometer, lazy vs eager loading, the time
// window, and every input error with its file and line.
#include "omnimapper/plugins/tum_rgbd_reader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "omnimapper/core/data/memory_budget.h"
#include "reader_test_util.h"
#include "rgbd_images.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

using core::Timestamp;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kW = omnimapper::testing::kImageWidth, kH = omnimapper::testing::kImageHeight;
using omnimapper::testing::depthValue;
using omnimapper::testing::writeColor;

void writeDepth(const fs::path& path, int k, int w = kW, int h = kH) {
  omnimapper::testing::writeImage(path, omnimapper::testing::depthImage(k, w, h));
}

// rgb {1.000, 1.015, 2.030}, depth {1.003, 1.006, 2.000}. associate.py takes
// (1.003, 1.000) first (3 ms), then (1.006, 1.015) (9 ms): a per-depth nearest
// search would pair 1.006 with 1.000 instead. 2.000/2.030 are 30 ms apart.
fs::path fixture(const std::string& name) {
  const fs::path dir = omnimapper::testing::scratchDir(name);
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  const char* rgb[] = {"1.000000", "1.015000", "2.030000"};
  const char* depth[] = {"1.003000", "1.006000", "2.000000"};
  std::string rgb_txt = "# color images\n# file: 'fixture'\n# timestamp filename\n";
  std::string depth_txt = "# depth maps\n# file: 'fixture'\n# timestamp filename\n";
  for (int k = 0; k < 3; ++k) {
    writeColor(dir / "rgb" / (std::string(rgb[k]) + ".png"), k);
    writeDepth(dir / "depth" / (std::string(depth[k]) + ".png"), k);
    rgb_txt += std::string(rgb[k]) + " rgb/" + rgb[k] + ".png\n";
    depth_txt += std::string(depth[k]) + " depth/" + depth[k] + ".png\n";
  }
  testing::writeFile(dir / "rgb.txt", rgb_txt);
  testing::writeFile(dir / "depth.txt", depth_txt);
  testing::writeFile(dir / "accelerometer.txt",
                     "# accelerometer data\n# timestamp ax ay az\n1.000000 0.5 -9.75 0.25\n"
                     "1.004000 0.25 -9.5 0.125\n");
  testing::writeFile(dir / "groundtruth.txt", "# ground truth\n1.0 0 0 0 0 0 0 1\n");
  return dir;
}

TumRgbdOptions smallOptions(const fs::path& dir) {
  TumRgbdOptions o;
  o.folder = dir;
  core::CameraIntrinsics k;
  k.fx = 10.0, k.fy = 12.0, k.cx = 3.5, k.cy = 2.5;
  o.intrinsics = k;
  return o;
}

constexpr auto open = omnimapper::testing::openReader<TumRgbdReader, TumRgbdOptions>;
constexpr auto openError = omnimapper::testing::openReaderError<TumRgbdReader, TumRgbdOptions>;

using omnimapper::testing::drain;

Timestamp ms(std::int64_t v) { return Timestamp(v * 1000000); }

TEST(TumRgbdReaderTest, AssociatesGreedilyByDifferenceWithinTheGap) {
  const auto dir = fixture("tum_assoc");
  auto r = open(smallOptions(dir));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), (std::vector<std::string>{"accelerometer", "rgbd"}));
  EXPECT_EQ(r->stats().pairs, 2u);
  EXPECT_EQ(r->stats().unmatched_rgb, 1u);
  EXPECT_EQ(r->stats().unmatched_depth, 1u);
  std::vector<core::Element> frames;
  for (const auto& e : drain(*r)) {
    if (e.sensor == "rgbd") frames.push_back(e);
  }
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_EQ(frames[0].stamp, ms(1003));  // the depth stamp
  EXPECT_EQ(frames[1].stamp, ms(1006));
  auto f0 = frames[0].rawAs<core::RgbdFrame>();
  auto f1 = frames[1].rawAs<core::RgbdFrame>();
  ASSERT_TRUE(f0 && f1);
  EXPECT_EQ(f0->color_stamp, ms(1000));
  EXPECT_EQ(f1->color_stamp, ms(1015));
  EXPECT_EQ(frames[0].location.line, 4u);  // depth.txt line of 1.003
  EXPECT_THAT(frames[0].location.path, HasSubstr("depth/1.003000.png"));

  // A wider gap also pairs 2.000 with 2.030.
  TumRgbdOptions wide = smallOptions(dir);
  wide.max_time_gap = 0.05;
  auto w = open(wide);
  ASSERT_TRUE(w);
  EXPECT_EQ(w->stats().pairs, 3u);
  EXPECT_EQ(w->stats().unmatched_rgb + w->stats().unmatched_depth, 0u);
  EXPECT_EQ(w->extent()->elements, 5u);
  EXPECT_EQ(w->extent()->span.start, ms(1000));
  EXPECT_EQ(w->extent()->span.end, ms(2000));
  EXPECT_EQ(w->groundTruthPath(), std::optional<std::filesystem::path>(dir / "groundtruth.txt"));
}

TEST(TumRgbdReaderTest, DepthIsMetresWithNanForZeroAndColourIsRgb) {
  const auto dir = fixture("tum_depth");
  auto r = open(smallOptions(dir));
  ASSERT_TRUE(r);
  auto e = r->next("rgbd");
  ASSERT_TRUE(e.ok() && e->has_value()) << e.error();
  auto f = (*e)->rawAs<core::RgbdFrame>();
  ASSERT_TRUE(f);
  EXPECT_EQ(f->depth.format, core::Image::Format::kDepth32f);
  ASSERT_EQ(f->depth.width, static_cast<std::uint32_t>(kW));
  ASSERT_EQ(f->depth.height, static_cast<std::uint32_t>(kH));
  EXPECT_TRUE(std::isnan(f->depth.depth[0]));
  for (int v = 0; v < kH; ++v) {
    for (int u = 0; u < kW; ++u) {
      if (u == 0 && v == 0) continue;
      EXPECT_EQ(f->depth.depth[v * kW + u], static_cast<float>(depthValue(0, u, v) / 5000.0));
    }
  }
  EXPECT_FLOAT_EQ(f->depth.depth[1 * kW + 2], 1012.0f / 5000.0f);
  EXPECT_EQ(f->color.format, core::Image::Format::kRgb8);
  const std::uint8_t* px = &f->color.bytes[3 * (2 * kW + 5)];  // (u, v) = (5, 2) of image 0
  EXPECT_EQ(px[0], 5);
  EXPECT_EQ(px[1], 22);
  EXPECT_EQ(px[2], 200);
  EXPECT_FALSE(f->cloud.has_value());
  EXPECT_EQ(f->intrinsics.width, static_cast<std::uint32_t>(kW));
  EXPECT_DOUBLE_EQ(f->intrinsics.fx, 10.0);

  // depth_factor 1000: the same PNG, five times deeper.
  TumRgbdOptions o = smallOptions(dir);
  o.depth_factor = 1000.0;
  auto r2 = open(o);
  auto e2 = r2->next("rgbd");
  ASSERT_TRUE(e2.ok() && e2->has_value());
  EXPECT_EQ((*e2)->rawAs<core::RgbdFrame>()->depth.depth[kW + 2], 1012.0f / 1000.0f);
}

TEST(TumRgbdReaderTest, CloudBackProjectsKnownPixelsAndKeepsNans) {
  const auto dir = fixture("tum_cloud");
  TumRgbdOptions o = smallOptions(dir);
  o.cloud = true;
  auto r = open(o);
  auto e = r->next("rgbd");
  ASSERT_TRUE(e.ok() && e->has_value());
  auto f = (*e)->rawAs<core::RgbdFrame>();
  ASSERT_TRUE(f && f->cloud);
  const core::PointCloud& c = *f->cloud;
  EXPECT_TRUE(c.organized());
  EXPECT_EQ(c.width, static_cast<std::uint32_t>(kW));
  EXPECT_EQ(c.height, static_cast<std::uint32_t>(kH));
  ASSERT_EQ(c.size(), static_cast<std::size_t>(kW * kH));
  EXPECT_TRUE(std::isnan(c.points[0].x()) && std::isnan(c.points[0].z()));
  // Pixel (u, v) = (6, 4): raw 1046 -> z = 0.2092 m; x = (6 - 3.5) z / 10, y = (4 - 2.5) z / 12.
  const Eigen::Vector3f p = c.points[4 * kW + 6];
  const double z = static_cast<float>(1046 / 5000.0);
  EXPECT_FLOAT_EQ(p.z(), static_cast<float>(z));
  EXPECT_FLOAT_EQ(p.x(), static_cast<float>(2.5 * z / 10.0));
  EXPECT_FLOAT_EQ(p.y(), static_cast<float>(1.5 * z / 12.0));
  // The principal point projects onto the optical axis: x, y > 0 right and below it.
  EXPECT_GT(p.x(), 0.0f);
  EXPECT_GT(p.y(), 0.0f);
  ASSERT_TRUE(c.hasColor());
  EXPECT_EQ(c.rgb[4 * kW + 6], (6u << 16) | (24u << 8) | 200u);

  o.cloud_stride = 3;  // columns 0, 3, 6; rows 0, 3
  auto s = open(o);
  auto es = s->next("rgbd");
  ASSERT_TRUE(es.ok() && es->has_value());
  const core::PointCloud& cs = *(*es)->rawAs<core::RgbdFrame>()->cloud;
  EXPECT_EQ(cs.width, 3u);
  EXPECT_EQ(cs.height, 2u);
  EXPECT_FLOAT_EQ(cs.points[1 * 3 + 2].z(), static_cast<float>(1036 / 5000.0));  // (6, 3)
}

TEST(TumRgbdReaderTest, IntrinsicsBuiltInDetectedOrRefused) {
  const fs::path dir = omnimapper::testing::scratchDir("rgbd_dataset_freiburg3_long_office");
  fs::create_directories(dir / "rgb");
  fs::create_directories(dir / "depth");
  writeColor(dir / "rgb" / "1.png", 0, 640, 480);
  writeDepth(dir / "depth" / "1.png", 0, 640, 480);
  testing::writeFile(dir / "rgb.txt", "1.0 rgb/1.png\n");
  testing::writeFile(dir / "depth.txt", "1.0 depth/1.png\n");
  TumRgbdOptions o;
  o.folder = dir;
  o.cloud = true;
  auto r = open(o);
  ASSERT_TRUE(r);
  EXPECT_EQ(r->sensors(), std::vector<std::string>{"rgbd"});
  EXPECT_DOUBLE_EQ(r->intrinsics().fx, 535.4);
  EXPECT_DOUBLE_EQ(r->intrinsics().fy, 539.2);
  EXPECT_DOUBLE_EQ(r->intrinsics().cx, 320.1);
  EXPECT_DOUBLE_EQ(r->intrinsics().cy, 247.6);
  EXPECT_FALSE(r->groundTruthPath().has_value());
  auto e = r->next();
  ASSERT_TRUE(e.ok() && e->has_value()) << e.error();
  auto f = (*e)->rawAs<core::RgbdFrame>();
  // Pixel (100, 200): raw 1000 + 2000 + 100 = 3100 -> z = 0.62 m.
  const double z = static_cast<float>(3100 / 5000.0);
  const Eigen::Vector3f p = f->cloud->points[200 * 640 + 100];
  EXPECT_FLOAT_EQ(p.x(), static_cast<float>((100 - 320.1) * z / 535.4));
  EXPECT_FLOAT_EQ(p.y(), static_cast<float>((200 - 247.6) * z / 539.2));

  o.camera = TumCamera::kFreiburg1;  // an explicit camera wins over the folder name
  EXPECT_DOUBLE_EQ(open(o)->intrinsics().fx, 517.3);
  EXPECT_DOUBLE_EQ(tumIntrinsics(TumCamera::kFreiburg2).cy, 249.7);
  EXPECT_EQ(tumCameraFromFolderName("rgbd_dataset_freiburg2_desk"), TumCamera::kFreiburg2);

  // Small images with built-in intrinsics: refused at load, naming the image.
  const auto small = fixture("tum_no_camera");
  TumRgbdOptions none;
  none.folder = small;
  EXPECT_THAT(openError(none), HasSubstr("cannot tell the camera from the folder name "
                                         "'omnimapper_test_tum_no_camera'"));
  none.camera = TumCamera::kFreiburg2;
  auto wrong = open(none);
  EXPECT_THAT(testing::errorOf(wrong->next("rgbd")),
              HasSubstr("depth.txt:4: depth image 'depth/1.003000.png' is 8x6 but "
                        "the built-in TUM intrinsics are for 640x480"));
}

TEST(TumRgbdReaderTest, AccelerometerSamplesMergeInTimeOrder) {
  const auto dir = fixture("tum_accel");
  auto r = open(smallOptions(dir));
  const auto all = drain(*r);
  ASSERT_EQ(all.size(), 4u);
  const char* sensors[] = {"accelerometer", "rgbd", "accelerometer", "rgbd"};
  const Timestamp stamps[] = {ms(1000), ms(1003), ms(1004), ms(1006)};
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].id, i);
    EXPECT_EQ(all[i].sensor, sensors[i]);
    EXPECT_EQ(all[i].stamp, stamps[i]);
  }
  auto imu = all[2].rawAs<core::ImuSample>();
  ASSERT_TRUE(imu && imu->linear_acceleration);
  EXPECT_EQ(*imu->linear_acceleration, Eigen::Vector3d(0.25, -9.5, 0.125));
  EXPECT_FALSE(imu->angular_velocity.has_value());
  EXPECT_EQ(all[2].location.line, 4u);

  // next(sensor) has its own cursor and gives the same ids.
  auto again = open(smallOptions(dir));
  auto a0 = again->next("accelerometer");
  auto a1 = again->next("accelerometer");
  auto f0 = again->next("rgbd");
  ASSERT_TRUE(a1.ok() && a1->has_value() && f0.ok() && f0->has_value());
  EXPECT_EQ((*a1)->id, 2u);
  EXPECT_EQ((*f0)->id, 1u);
  EXPECT_FALSE(again->next("rgb").ok());
}

TEST(TumRgbdReaderTest, LazyLoadReadsTheSameFrameAndWindowSelects) {
  const auto dir = fixture("tum_lazy");
  auto eager = open(smallOptions(dir));
  auto lazy = open(smallOptions(dir));
  core::ReaderOptions ro;
  ro.load_raw = false;
  ASSERT_TRUE(lazy->setOptions(ro).ok());
  auto e = eager->next("rgbd");
  auto l = lazy->next("rgbd");
  ASSERT_TRUE(e.ok() && l.ok() && e->has_value() && l->has_value());
  core::Element le = **l;
  EXPECT_FALSE(le.hasRaw());
  auto budget = std::make_shared<core::MemoryBudget>();
  lazy->setMemoryBudget(budget);
  ASSERT_TRUE(lazy->load(le).ok());
  auto a = (*e)->rawAs<core::RgbdFrame>();
  auto b = le.rawAs<core::RgbdFrame>();
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->color.bytes, b->color.bytes);
  ASSERT_EQ(a->depth.depth.size(), b->depth.depth.size());
  for (std::size_t i = 1; i < a->depth.depth.size(); ++i)
    EXPECT_EQ(a->depth.depth[i], b->depth.depth[i]);
  EXPECT_EQ(budget->used(), le.rawBytes());

  // Window [1.0035, 1.0065] s: the accelerometer sample at 1.004 and the frame at 1.006.
  auto w = open(smallOptions(dir));
  ASSERT_TRUE(w);
  const auto in =
      omnimapper::testing::drainWindow(*w, Timestamp(1003500000), Timestamp(1006500000));
  ASSERT_EQ(in.size(), 2u);
  EXPECT_EQ(in[0].sensor, "accelerometer");
  EXPECT_EQ(in[1].stamp, ms(1006));
  EXPECT_EQ(in[1].id, 3u);
}

TEST(TumRgbdReaderTest, MalformedAndUnsortedListsUnderEachPolicy) {
  const auto dir = fixture("tum_bad_lists");
  testing::writeFile(dir / "rgb.txt",
                     "# timestamp filename\n1.000000 rgb/1.000000.png\n1.015000\n"
                     "1.015000 rgb/1.015000.png\n");
  auto o = smallOptions(dir);
  EXPECT_THAT(openError(o), HasSubstr("tum_rgbd: rgb.txt:3: expected 2 fields (timestamp "
                                      "filename), found 1"));
  testing::writeFile(dir / "rgb.txt", "1.000000 rgb/1.000000.png\nsoon rgb/1.015000.png\n");
  EXPECT_THAT(openError(o), HasSubstr("rgb.txt:2: timestamp 'soon'"));

  testing::writeFile(
      dir / "rgb.txt",
      "1.015000 rgb/1.015000.png\n1.000000 rgb/1.000000.png\n1.000000 rgb/1.000000.png\n");
  EXPECT_THAT(openError(o), HasSubstr("rgb.txt:2: timestamp 1.000000000 s is before the one of "
                                      "line 1 (1.015000000 s); stamps must increase"));
  o.error_policy = io::OrderPolicy::kSkip;
  auto skip = open(o);
  ASSERT_TRUE(skip);
  EXPECT_EQ(skip->stats().dropped_unsorted, 2u);  // both 1.000 lines are before 1.015
  EXPECT_EQ(skip->stats().pairs, 1u);             // 1.015 pairs with 1.006 (9 ms)
  o.error_policy = io::OrderPolicy::kReorder;
  auto re = open(o);
  ASSERT_TRUE(re);
  EXPECT_EQ(re->stats().dropped_duplicates, 1u);
  EXPECT_EQ(re->stats().reordered, 2u);
  EXPECT_EQ(re->stats().pairs, 2u);

  testing::writeFile(dir / "rgb.txt", "1.000000 rgb/1.000000.png\n");
  testing::writeFile(dir / "accelerometer.txt", "1.0 0.5 -9.75\n");
  o.error_policy = io::OrderPolicy::kFail;
  EXPECT_THAT(openError(o), HasSubstr("accelerometer.txt:1: expected 4 fields (timestamp ax ay "
                                      "az), found 3"));
  testing::writeFile(dir / "accelerometer.txt", "1.0 0.5 x 1\n");
  EXPECT_THAT(openError(o), HasSubstr("accelerometer.txt:1: ay: 'x' is not a finite number"));
  o.error_policy = io::OrderPolicy::kSkip;
  auto dropped = open(o);
  ASSERT_TRUE(dropped);
  EXPECT_EQ(dropped->stats().malformed_skipped, 1u);
  EXPECT_EQ(dropped->sensors().size(), 2u);
}

TEST(TumRgbdReaderTest, MissingFolderListsAndImagesAreNamed) {
  TumRgbdOptions o = smallOptions("/nonexistent/rgbd_dataset_freiburg1_xyz");
  EXPECT_THAT(openError(o), HasSubstr("dataset folder '/nonexistent/rgbd_dataset_freiburg1_xyz' "
                                      "does not exist"));
  const auto dir = fixture("tum_missing");
  fs::remove(dir / "depth.txt");
  EXPECT_THAT(openError(smallOptions(dir)), HasSubstr("no depth.txt in '" + dir.string()));

  const auto img = fixture("tum_missing_image");
  fs::remove(img / "depth" / "1.006000.png");
  auto r = open(smallOptions(img));
  ASSERT_TRUE(r);
  ASSERT_TRUE(r->next("rgbd").ok());
  EXPECT_THAT(testing::errorOf(r->next("rgbd")),
              HasSubstr("tum_rgbd: depth.txt:5: depth image '" +
                        (img / "depth" / "1.006000.png").string() + "' does not exist"));
  testing::writeFile(img / "rgb" / "1.000000.png", "not a png");
  auto r2 = open(smallOptions(img));
  auto e2 = r2->next("rgbd");
  ASSERT_FALSE(e2.ok());
  EXPECT_THAT(e2.error(), HasSubstr("rgb.txt:4: cannot read colour image"));
  EXPECT_THAT(e2.error(), HasSubstr("1.000000.png"));
}

TEST(TumRgbdReaderTest, EightBitDepthIsRefusedAtLoad) {
  const auto dir = fixture("tum_depth_type");
  writeColor(dir / "depth" / "1.003000.png", 0);  // 8-bit colour where depth belongs
  auto lazy = open(smallOptions(dir));
  core::ReaderOptions ro;
  ro.load_raw = false;
  ASSERT_TRUE(lazy->setOptions(ro).ok());
  auto e = lazy->next("rgbd");
  ASSERT_TRUE(e.ok() && e->has_value());  // lazy: indexing does not open images
  core::Element el = **e;
  const core::Status s = lazy->load(el);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("depth.txt:4: depth image 'depth/1.003000.png' is 8-bit "
                                     "unsigned 3-channel; expected a 16-bit single-channel PNG"));
}

TEST(TumRgbdReaderTest, RegistryParameters) {
  core::PluginRegistry registry;
  ASSERT_TRUE(registerTumRgbdReader(registry).ok());
  const auto dir = fixture("tum_registry");
  core::ParameterMap p("dataset.params");
  p.set("path", dir.string());
  p.set("fx", 10.0, 3);
  p.set("fy", 12.0, 4);
  p.set("cx", 3.5, 5);
  auto partial = registry.createDatasetReader("tum_rgbd", "dataset", p);
  ASSERT_FALSE(partial.ok());
  EXPECT_THAT(partial.error(), HasSubstr("dataset.params.cy: missing; explicit intrinsics need"));
  p.set("cy", 2.5, 6);
  p.set("cloud", true);
  p.set("max_time_gap", 0.05);
  p.set("error_policy", "fail");
  auto made = registry.createDatasetReader("tum_rgbd", "dataset", p);
  ASSERT_TRUE(made.ok()) << made.error();
  auto e = (*made)->next("rgbd");
  ASSERT_TRUE(e.ok() && e->has_value());
  EXPECT_TRUE((*e)->rawAs<core::RgbdFrame>()->cloud.has_value());
  p.set("max_gap", 0.05, 9);
  EXPECT_THAT(testing::errorOf(registry.createDatasetReader("tum_rgbd", "dataset", p)),
              HasSubstr("max_gap"));
  core::ParameterMap q("dataset.params");
  q.set("path", dir.string());
  q.set("camera", "freiburg4", 2);
  EXPECT_THAT(testing::errorOf(registry.createDatasetReader("tum_rgbd", "dataset", q)),
              HasSubstr("dataset.params.camera (line 2): unknown TUM camera"));
}

}  // namespace
}  // namespace omnimapper::plugins
