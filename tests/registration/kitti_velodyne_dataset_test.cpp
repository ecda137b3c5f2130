// kitti_velodyne on the 21 real KITTI 00 scans (frames 80..100) with the
// official ground truth: counts, stamps, cloud sizes, and that the ground
// truth in the Velodyne frame aligns consecutive scans (GICP between scan
// pairs agrees with the ground-truth relative pose).
#include <gtest/gtest.h>

#include "omnimapper/plugins/kitti_velodyne_reader.h"
#include "omnimapper/registration/registration.h"
#include "omnimapper/registration/voxel_grid.h"
#include "test_data.h"

namespace omnimapper::plugins {
namespace {

namespace fs = std::filesystem;
namespace reg = omnimapper::registration;

TEST(KittiVelodyneDatasetTest, Kitti00Frames80To100) {
  const fs::path dir = omnimapper::testing::dataPath("lidar3d/kitti00_velodyne_80_100");
  const fs::path gt = omnimapper::testing::dataPath("trajectories/KITTI_00_gt.txt");
  if (!fs::exists(dir) || !fs::exists(gt)) GTEST_SKIP() << "no KITTI scans (OMNIMAPPER_DATA)";
  KittiVelodyneOptions o;
  o.folder = dir;
  o.ground_truth = gt;
  o.ground_truth_dir = omnimapper::testing::scratchDir("kitti_velo_dataset");
  auto r = KittiVelodyneReader::open(o);
  ASSERT_TRUE(r.ok()) << r.error();
  KittiVelodyneReader& reader = **r;
  ASSERT_EQ(reader.numElements(), 21u);
  EXPECT_TRUE(reader.hasCalibration());
  // times.txt lines = KITTI 00's stamps of frames 80..100.
  EXPECT_EQ(reader.timeSpan().start, core::Timestamp(8293470000));
  const core::Trajectory& truth = reader.groundTruthTrajectory();
  ASSERT_EQ(truth.size(), 21u);
  EXPECT_NEAR(truth.length(), 10.85, 0.05);  // the MANIFEST's 10.85 m

  std::vector<std::shared_ptr<const core::PointCloud>> clouds;
  while (true) {
    auto e = reader.next();
    ASSERT_TRUE(e.ok()) << e.error();
    if (!*e) break;
    auto c = (**e).rawAs<core::PointCloud>();
    ASSERT_TRUE(c);
    EXPECT_GE(c->size(), 117000u);
    EXPECT_LE(c->size(), 123000u);
    clouds.push_back(c);
  }
  ASSERT_EQ(clouds.size(), 21u);

  // Consecutive pairs registered with GICP agree with Tr^-1 GT Tr: this
  // fails when the frame convention (or the line offset) is wrong.
  reg::RegistrationOptions ro;
  ro.max_correspondence_distance = 1.0;
  const auto po = reg::PrepareOptions::forMethod(reg::Method::kGicp);
  double worst = 0.0;
  for (std::size_t i = 0; i + 1 < clouds.size(); i += 5) {
    auto target = reg::PreparedCloud::create(reg::voxelDownsample(reg::toPoints(*clouds[i]), 0.5),
                                             po, "target");
    auto source = reg::PreparedCloud::create(
        reg::voxelDownsample(reg::toPoints(*clouds[i + 1]), 0.5), po, "source");
    ASSERT_TRUE(target.ok() && source.ok());
    const core::Pose3 rel = truth.pose(i).between(truth.pose(i + 1));
    Eigen::Isometry3d T_gt = Eigen::Isometry3d::Identity();
    T_gt.linear() = rel.rotationMatrix();
    T_gt.translation() = rel.translation();
    auto res = reg::align(*target, *source, Eigen::Isometry3d::Identity(), ro);
    ASSERT_TRUE(res.ok()) << res.error();
    const double err = (T_gt.inverse() * res->T_target_source).translation().norm();
    worst = std::max(worst, err);
    EXPECT_LT(err, 0.05) << "pair " << i << ": GT step " << rel.translation().norm() << " m";
  }
  std::cout << "worst GICP vs GT step error: " << worst << " m\n";
}

}  // namespace
}  // namespace omnimapper::plugins
