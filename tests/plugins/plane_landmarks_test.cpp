// plane_landmarks, plane_relations and the landmarks output on synthetic
// planes with known ground truth: the fit and its covariance, hulls and
// their overlap, data association, extraction from organised (rendered
// depth) and unorganised clouds, the plugins against a FakeMapperContext.
#include "omnimapper/plugins/plane_landmarks.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

#include "camera_fixture.h"
#include "omnimapper/core/graph/plane_factors.h"
#include "omnimapper/core/mapper/map_snapshot.h"
#include "omnimapper/plugins/landmarks_output.h"
#include "omnimapper/plugins/plane_fit.h"
#include "omnimapper/plugins/plane_relations.h"
#include "plugin_test_context.h"

namespace omnimapper::plugins {
namespace {

using core::Key;
using core::Pose3;
constexpr double kDeg = M_PI / 180.0;

// Points on the patch c + [-a, a] e1 + [-b, b] e2 of the plane with normal n,
// with Gaussian noise `sigma` along n.
std::vector<Eigen::Vector3d> patch(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double a,
                                   double b, int count, double sigma, std::mt19937& gen) {
  const Eigen::Matrix<double, 3, 2> B = core::planeTangentBasis(n.normalized());
  std::uniform_real_distribution<double> ua(-a, a), ub(-b, b);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < count; ++i)
    pts.push_back(c + B.col(0) * ua(gen) + B.col(1) * ub(gen) + n.normalized() * noise(gen));
  return pts;
}

// Appends `points` (as floats) to the unorganised `cloud`; width and height are the caller's.
void appendPoints(const std::vector<Eigen::Vector3d>& points, core::PointCloud* cloud) {
  for (const auto& p : points) cloud->points.push_back(p.cast<float>());
}

TEST(PlaneFit, RecoversAKnownPlaneOrientedTowardsTheOrigin) {
  std::mt19937 gen(1);
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 1.0).normalized();
  const Eigen::Vector3d c(0.5, 0.2, 2.0);
  auto fit = fitPlane(patch(c, n, 0.5, 0.4, 5000, 0.003, gen));
  ASSERT_TRUE(fit.ok()) << fit.error();
  // The origin is on the far side of +n (n . 0 + d = -n . c < 0), so the fit flips n.
  EXPECT_GT(fit->d, 0.0);
  EXPECT_LT(std::acos(std::abs(fit->normal.dot(n))), 0.2 * kDeg);
  EXPECT_LT(fit->normal.dot(n), 0.0);
  EXPECT_NEAR(fit->d, n.dot(c), 0.001);
  EXPECT_NEAR(fit->rms, 0.003, 0.0003);
  EXPECT_EQ(fit->count, 5000u);
  // The hull spans (almost) the 1.0 x 0.8 m patch.
  const double area = polygonArea(projectToPlane(fit->hull, fit->coefficients()));
  EXPECT_NEAR(area, 0.8, 0.02);
  for (const Eigen::Vector3d& p : fit->hull) EXPECT_NEAR(fit->distance(p), 0.0, 1e-9);
}

TEST(PlaneFit, RejectsTooFewCollinearOrNonFinitePoints) {
  EXPECT_FALSE(fitPlane({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(1, 0, 1)}).ok());
  EXPECT_FALSE(fitPlane({{0, 0, 1}, {1, 0, 1}, {2, 0, 1}, {3, 0, 1}}).ok());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto r = fitPlane({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}, {nan, 0, 1}});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("not finite"), std::string::npos);
}

// The covariance of (B^T n, d) predicted from the inlier moments matches the
// spread of repeated fits (Monte Carlo), with the floors switched off.
TEST(PlaneFit, CovarianceMatchesMonteCarlo) {
  std::mt19937 gen(2);
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, 0.2, -1.0).normalized();
  const Eigen::Vector3d c(0.3, -0.2, 1.8);
  PlaneNoiseOptions o;
  o.point_sigma = 1e-6;
  o.min_sigma_angle = 0.0;
  o.min_sigma_distance = 0.0;
  auto reference = fitPlane(patch(c, n, 0.4, 0.3, 400, 0.01, gen));
  ASSERT_TRUE(reference.ok());
  const Eigen::Matrix<double, 3, 2> B = core::planeTangentBasis(reference->normal);
  Eigen::Matrix3d predicted = planeCovariance(*reference, o);
  Eigen::Matrix3d empirical = Eigen::Matrix3d::Zero();
  const int trials = 2000;
  const Eigen::Vector3d n_true = reference->normal.dot(n) > 0 ? n : Eigen::Vector3d(-n);
  const double d_t = -n_true.dot(c);
  for (int i = 0; i < trials; ++i) {
    auto f = fitPlane(patch(c, n, 0.4, 0.3, 400, 0.01, gen));
    ASSERT_TRUE(f.ok());
    Eigen::Vector3d e;
    e.head<2>() = B.transpose() * (f->normal - n_true);
    e(2) = f->d - d_t;
    empirical += e * e.transpose() / trials;
  }
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(std::sqrt(empirical(k, k)) / std::sqrt(predicted(k, k)), 1.0, 0.15)
        << "axis " << k << "\npredicted\n"
        << predicted << "\nempirical\n"
        << empirical;
  }
  // The floors add in quadrature.
  PlaneNoiseOptions floors = o;
  floors.min_sigma_angle = 1.0 * kDeg;
  floors.min_sigma_distance = 0.02;
  const Eigen::Matrix3d with = planeCovariance(*reference, floors);
  EXPECT_NEAR(with(0, 0) - predicted(0, 0), std::pow(1.0 * kDeg, 2), 1e-12);
  EXPECT_NEAR(with(2, 2) - predicted(2, 2), 0.02 * 0.02, 1e-12);
}

TEST(PlaneFit, TransformMovesPlaneAndPointsConsistently) {
  std::mt19937 gen(3);
  auto fit = fitPlane(patch({0, 0, 2}, {0, 0.3, -1}, 0.5, 0.5, 500, 0.0, gen));
  ASSERT_TRUE(fit.ok());
  const Pose3 T(Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())),
                Eigen::Vector3d(1, -2, 0.5));
  const PlaneFit moved = transformPlane(T, *fit);
  EXPECT_NEAR(moved.distance(T * fit->centroid), 0.0, 1e-12);
  for (const Eigen::Vector3d& p : moved.hull) EXPECT_NEAR(moved.distance(p), 0.0, 1e-9);
  const PlaneFit back = transformPlane(T.inverse(), moved);
  EXPECT_NEAR((back.coefficients() - fit->coefficients()).norm(), 0.0, 1e-12);
  EXPECT_NEAR((back.scatter - fit->scatter).norm(), 0.0, 1e-9);
  const PlaneFit flipped = flipPlane(*fit);
  EXPECT_NEAR((flipped.coefficients() + fit->coefficients()).norm(), 0.0, 1e-15);
}

TEST(ConvexHull, SquareWithInteriorPointsAndIntersection) {
  std::vector<Eigen::Vector2d> pts = {{0, 0}, {2, 0}, {2, 2}, {0, 2}, {1, 1}, {0.5, 1.5}, {1, 0}};
  const auto hull = convexHull2d(pts);
  ASSERT_EQ(hull.size(), 4u);  // the collinear (1, 0) is dropped
  EXPECT_NEAR(polygonArea(hull), 4.0, 1e-12);
  const auto shifted = convexHull2d({{1, 1}, {3, 1}, {3, 3}, {1, 3}});
  EXPECT_NEAR(polygonArea(intersectConvex(hull, shifted)), 1.0, 1e-12);
  EXPECT_TRUE(intersectConvex(hull, convexHull2d({{5, 5}, {6, 5}, {6, 6}})).empty());
  // On a 3D plane: the overlap over the smaller hull.
  const Eigen::Vector4d floor(0, 0, 1, 0);
  const auto a = liftFromPlane(hull, floor), b = liftFromPlane(shifted, floor);
  EXPECT_NEAR(hullOverlap(a, b, floor), 0.25, 1e-12);
  EXPECT_NEAR(hullOverlap(a, a, floor), 1.0, 1e-12);
}

PlaneFit measured(const Eigen::Vector3d& c, const Eigen::Vector3d& n, double half,
                  std::mt19937& gen) {
  auto f = fitPlane(patch(c, n, half, half, 400, 0.002, gen));
  EXPECT_TRUE(f.ok());
  return *f;
}

TEST(PlaneAssociation, GatesOnAngleDistanceAndOverlap) {
  std::mt19937 gen(4);
  // Landmarks seen from the origin: the floor below, a wall ahead, a table top.
  std::vector<PlaneLandmark> lms;
  for (const auto& [c, n] : std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>{
           {{2, 0, -1.5}, {0, 0, 1}}, {{3, 0, 0}, {1, 0, 0}}, {{2, 2, -0.8}, {0, 0, 1}}}) {
    const PlaneFit f = measured(c, n, 0.6, gen);
    PlaneLandmark l;
    l.key = Key('p', lms.size());
    l.plane = f.coefficients();
    l.hull = f.hull;
    lms.push_back(l);
  }
  PlaneAssociationOptions o;
  // The floor again, a bit further on and slightly tilted: the floor.
  Eigen::Vector3d tilted =
      Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  EXPECT_EQ(associatePlane(measured({2.5, 0.3, -1.52}, tilted, 0.6, gen), lms, o), 0u);
  EXPECT_EQ(associatePlane(measured({3.02, 0.4, 0.1}, {1, 0, 0}, 0.6, gen), lms, o), 1u);
  // Parallel to the floor but 0.7 m higher: the table (not the floor).
  EXPECT_EQ(associatePlane(measured({2.1, 2.1, -0.8}, {0, 0, 1}, 0.3, gen), lms, o), 2u);
  // A floor patch far from every seen part: boundary test fails -> new landmark...
  EXPECT_FALSE(associatePlane(measured({8, -6, -1.5}, {0, 0, 1}, 0.5, gen), lms, o).has_value());
  // ...unless the boundary test is off.
  PlaneAssociationOptions no_overlap = o;
  no_overlap.min_overlap = 0.0;
  EXPECT_EQ(associatePlane(measured({8, -6, -1.5}, {0, 0, 1}, 0.5, gen), lms, no_overlap), 0u);
  // 20 deg off the wall: new.
  const Eigen::Vector3d off =
      Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitZ()) * Eigen::Vector3d::UnitX();
  EXPECT_FALSE(associatePlane(measured({3, 0, 0}, off, 0.6, gen), lms, o).has_value());
  // The wall's other face (seen from behind, normal reversed): another surface.
  PlaneFit behind = flipPlane(measured({3.0, 0, 0}, {1, 0, 0}, 0.6, gen));
  EXPECT_FALSE(associatePlane(behind, lms, o).has_value());
}

// ---- extraction -----------------------------------------------------------------

struct Room {
  // Inside a 6 x 6 x 2.5 m box: floor z = 0, walls x, y = +-3, ceiling 2.5,
  // as planes n . p + d = 0 with n pointing into the room.
  std::vector<Eigen::Vector4d> planes = {{0, 0, 1, 0},  {-1, 0, 0, 3}, {1, 0, 0, 3},
                                         {0, -1, 0, 3}, {0, 1, 0, 3},  {0, 0, -1, 2.5}};
};

core::CameraIntrinsics smallCamera() { return test::centredCamera(120.0, 160, 120); }

// Depth of the room from a camera at T_world_camera (x right, y down, z forward).
core::Image renderRoom(const Pose3& T_wc, const core::CameraIntrinsics& k) {
  core::Image img;
  img.format = core::Image::Format::kDepth32f;
  img.width = k.width;
  img.height = k.height;
  img.depth.assign(static_cast<std::size_t>(k.width) * k.height, std::nanf(""));
  const Eigen::Matrix3d R = T_wc.rotationMatrix();
  for (std::uint32_t v = 0; v < k.height; ++v) {
    for (std::uint32_t u = 0; u < k.width; ++u) {
      const Eigen::Vector3d ray((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);
      double best = std::numeric_limits<double>::infinity();
      for (const Eigen::Vector4d& p : Room().planes) {
        const Eigen::Vector3d n_c = R.transpose() * p.head<3>();
        const double d_c = p(3) + p.head<3>().dot(T_wc.translation());
        const double denom = n_c.dot(ray);
        if (std::abs(denom) < 1e-9) continue;
        const double z = -d_c / denom;
        if (z > 0 && z < best) best = z;
      }
      img.depth[static_cast<std::size_t>(v) * k.width + u] = static_cast<float>(best);
    }
  }
  return img;
}

// A camera at height 1.2 m looking along +x (world), pitched down by `pitch`
// and turned by `yaw`, so it sees the floor and the wall x = 3 (and at a
// yaw, a side wall).
Pose3 cameraPose(const Eigen::Vector3d& position, double yaw, double pitch) {
  Eigen::Matrix3d R_look;  // camera axes (x right, y down, z forward) for looking along +x
  R_look << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
                            R_look *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return Pose3(R, position);
}

PlaneExtractionOptions smallCloudOptions() {
  PlaneExtractionOptions o;
  o.stride = 1;
  o.min_inliers = 300;
  o.max_depth = 10.0;
  return o;
}

TEST(PlaneExtraction, OrganisedRenderedRoomGivesItsVisiblePlanes) {
  const core::CameraIntrinsics k = smallCamera();
  const Pose3 T_wc = cameraPose({0, 0, 1.2}, 35 * kDeg, -25 * kDeg);
  auto cloud = backProjectDepth(renderRoom(T_wc, k), k, 1, 0.3, 10.0);
  ASSERT_TRUE(cloud.ok()) << cloud.error();
  ASSERT_TRUE(cloud->organized());
  auto planes = extractPlanes(*cloud, smallCloudOptions());
  ASSERT_TRUE(planes.ok()) << planes.error();
  ASSERT_GE(planes->size(), 3u);  // floor, wall x = 3, wall y = 3
  int matched = 0;
  for (const PlaneFit& f : *planes) {
    const PlaneFit w = transformPlane(T_wc, f);
    EXPECT_GT(f.d, 0.0);
    for (const Eigen::Vector4d& p : Room().planes) {
      if (w.normal.dot(p.head<3>()) > std::cos(0.5 * kDeg) && std::abs(w.d - p(3)) < 0.005) {
        ++matched;
        break;
      }
    }
  }
  EXPECT_EQ(matched, static_cast<int>(planes->size())) << "every plane found is a room plane";
}

TEST(PlaneExtraction, UnorganisedCloudByRansac) {
  std::mt19937 gen(5);
  core::PointCloud cloud;
  appendPoints(patch({0, 0, 2}, {0, 0, 1}, 1.0, 1.0, 3000, 0.003, gen), &cloud);
  appendPoints(patch({1.5, 0, 1.5}, {1, 0, 0.2}, 0.6, 0.6, 1500, 0.003, gen), &cloud);
  std::uniform_real_distribution<double> clutter(-2, 2);
  for (int i = 0; i < 300; ++i)
    cloud.points.emplace_back(clutter(gen), clutter(gen), 2 + clutter(gen));
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  PlaneExtractionOptions o;
  o.min_inliers = 500;
  auto planes = extractPlanes(cloud, o);
  ASSERT_TRUE(planes.ok()) << planes.error();
  ASSERT_EQ(planes->size(), 2u);
  EXPECT_LT(std::acos(std::abs((*planes)[0].normal.z())), 0.5 * kDeg);
  EXPECT_NEAR((*planes)[0].d, 2.0, 0.005);
  EXPECT_LT(std::acos(std::abs((*planes)[1].normal.dot(Eigen::Vector3d(1, 0, 0.2).normalized()))),
            1.0 * kDeg);
  // A wavy surface (2 cm amplitude) is no plane: max_rms drops it, keeping the two flat ones.
  core::PointCloud wavy = cloud;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 3000; ++i) {
    const double x = u(gen), y = u(gen);
    wavy.points.emplace_back(x, y, 4.0 + 0.02 * std::sin(6.0 * x) * std::cos(5.0 * y));
  }
  wavy.width = static_cast<std::uint32_t>(wavy.points.size());
  PlaneExtractionOptions strict = o;
  strict.max_rms = 0.005;
  auto flat_only = extractPlanes(wavy, strict);
  ASSERT_TRUE(flat_only.ok());
  EXPECT_EQ(flat_only->size(), 2u);
  for (const PlaneFit& f : *flat_only) EXPECT_LT(f.rms, 0.005);
  strict.max_rms = 0.05;
  EXPECT_GT(extractPlanes(wavy, strict)->size(), 2u);
  // A malformed cloud is an error, not a crash.
  core::PointCloud bad = cloud;
  bad.height = 2;
  EXPECT_FALSE(extractPlanes(bad, o).ok());
}

// A region that leaked across a small step (a picture 12 mm in front of a
// wall, within RANSAC's 2 cm) pulls the least-squares plane off the wall; the
// trimmed refit (trim_sigmas) drops it and recovers the wall.
TEST(PlaneExtraction, TrimmedRefitDropsALeakedStep) {
  std::mt19937 gen(11);
  core::PointCloud cloud;
  appendPoints(patch({0, 0, 2}, {0, 0, 1}, 1.0, 1.0, 4000, 0.0003, gen), &cloud);
  appendPoints(patch({0.35, 0.35, 1.988}, {0, 0, 1}, 0.3, 0.3, 1000, 0.0003, gen), &cloud);
  cloud.width = static_cast<std::uint32_t>(cloud.points.size());
  cloud.height = 1;
  PlaneExtractionOptions o;
  o.min_inliers = 500;
  o.trim_sigmas = 0.0;
  auto plain = extractPlanes(cloud, o);
  ASSERT_TRUE(plain.ok() && !plain->empty());
  EXPECT_EQ(plain->front().count, 5000u) << "RANSAC takes wall and picture as one plane";
  EXPECT_GT(std::abs(plain->front().d - 2.0), 0.0015) << "the plain refit is pulled off the wall";
  o.trim_sigmas = 3.0;
  auto trimmed = extractPlanes(cloud, o);
  ASSERT_TRUE(trimmed.ok() && !trimmed->empty());
  const PlaneFit& wall = trimmed->front();
  EXPECT_NEAR(static_cast<double>(wall.count), 4000.0, 40.0);
  EXPECT_NEAR(wall.d, 2.0, 3e-4);
  EXPECT_LT(std::acos(std::min(1.0, std::abs(wall.normal.z()))), 0.05 * kDeg);
  EXPECT_LT(wall.rms, 0.0005);
}

TEST(PlaneExtraction, BackProjectRejectsBadInput) {
  core::Image colour;
  colour.format = core::Image::Format::kRgb8;
  EXPECT_FALSE(backProjectDepth(colour, smallCamera(), 1, 0.3, 5).ok());
  core::CameraIntrinsics k;  // fx = 0
  core::Image depth = renderRoom(cameraPose({0, 0, 1}, 0, 0), smallCamera());
  EXPECT_FALSE(backProjectDepth(depth, k, 1, 0.3, 5).ok());
  auto strided = backProjectDepth(depth, smallCamera(), 4, 0.3, 10);
  ASSERT_TRUE(strided.ok());
  EXPECT_EQ(strided->width, 40u);
  EXPECT_EQ(strided->height, 30u);
}

// ---- the plugins ------------------------------------------------------------------

core::Element rgbdElement(core::ElementId id, double t, const Pose3& T_wc) {
  auto frame = std::make_shared<core::RgbdFrame>();
  frame->intrinsics = smallCamera();
  frame->depth = renderRoom(T_wc, frame->intrinsics);
  core::Element e;
  e.id = id;
  e.stamp = core::Timestamp::fromSeconds(t);
  e.sensor = "rgbd";
  e.raw = frame;
  return e;
}

PlaneLandmarksOptions pluginOptions() {
  PlaneLandmarksOptions o;
  o.sensors = {"rgbd"};
  o.extraction = smallCloudOptions();
  return o;
}

TEST(PlaneLandmarksPlugin, AssociatesAcrossFramesAndFactorsVanishAtTruth) {
  test::FakeMapperContext ctx(3);
  auto plugin = PlaneLandmarksPlugin::create("planes", pluginOptions());
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  ASSERT_TRUE((*plugin)->start(ctx).ok());
  const std::vector<Pose3> poses = {cameraPose({0, 0, 1.2}, 35 * kDeg, -25 * kDeg),
                                    cameraPose({0.3, 0.2, 1.25}, 40 * kDeg, -22 * kDeg),
                                    cameraPose({0.5, 0.1, 1.2}, 30 * kDeg, -28 * kDeg)};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    ctx.setEstimate(core::X(i), core::Variable::fromPose3(poses[i]));  // what the odometry says
    ASSERT_TRUE((*plugin)->process(rgbdElement(i, 0.1 * i, poses[i])).ok());
  }
  // The same three surfaces every time: three landmarks, each seen three times.
  EXPECT_EQ((*plugin)->landmarks().size(), 3u);
  for (const PlaneLandmark& l : (*plugin)->landmarks()) EXPECT_EQ(l.observations, 3u);
  EXPECT_EQ(ctx.variables().size(), 3u);
  const auto factors = ctx.factors();
  ASSERT_EQ(factors.size(), 9u);
  for (const auto& f : factors) {
    ASSERT_EQ(f.factor->typeName(), "PosePlane3");
    EXPECT_EQ(f.metadata.plugin, "planes");
    EXPECT_EQ(f.factor->robustKernel().type(), core::RobustKernel::Type::kHuber);
    const core::Variable pose = *ctx.estimate(f.factor->keys()[0]);
    const core::Variable plane = *ctx.estimate(f.factor->keys()[1]);
    const double* x[2] = {pose.data(), plane.data()};
    EXPECT_LT(f.factor->chi2(x), 1e-2);  // rendered, noise-free depth
  }
  // Every landmark is a room plane.
  for (const auto& [key, v] : ctx.variables()) {
    bool found = false;
    for (const Eigen::Vector4d& p : Room().planes) found |= (v.plane3() - p).norm() < 0.01;
    EXPECT_TRUE(found) << key.toString() << " " << v.plane3().transpose();
  }
  EXPECT_EQ(ctx.attached().size(), 3u);
}

TEST(PlaneLandmarksPlugin, KeyframesOnlySkipsFramesWithoutAPose) {
  test::FakeMapperContext ctx(3);
  PlaneLandmarksOptions o = pluginOptions();
  o.keyframes_only = true;
  auto plugin = PlaneLandmarksPlugin::create("planes", o);
  ASSERT_TRUE(plugin.ok());
  ASSERT_TRUE((*plugin)->start(ctx).ok());
  const Pose3 T = cameraPose({0, 0, 1.2}, 35 * kDeg, -25 * kDeg);
  ASSERT_TRUE((*plugin)->process(rgbdElement(0, 0.0, T)).ok());
  EXPECT_TRUE(ctx.factors().empty());
  EXPECT_TRUE(ctx.poses().empty());  // it made no pose
  const Key k =
      ctx.getSymbolAtTime(core::Timestamp::fromSeconds(0.1));  // "the odometry's keyframe"
  ctx.setEstimate(k, core::Variable::fromPose3(T));
  ASSERT_TRUE((*plugin)->process(rgbdElement(1, 0.1, T)).ok());
  EXPECT_EQ(ctx.factors().size(), 3u);
}

TEST(PlaneLandmarksPlugin, BadInputIsAnErrorNamingTheElement) {
  test::FakeMapperContext ctx(3);
  auto plugin = PlaneLandmarksPlugin::create("planes", pluginOptions());
  ASSERT_TRUE(plugin.ok());
  ASSERT_TRUE((*plugin)->start(ctx).ok());
  core::Element e = rgbdElement(0, 0.0, cameraPose({0, 0, 1.2}, 0, 0));
  e.raw = std::make_shared<core::Image>();
  const core::Status s = (*plugin)->process(e);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("plane_landmarks 'planes'"), std::string::npos) << s.message();
  // All-invalid depth: no planes, no factors, no error.
  core::Element empty = rgbdElement(1, 0.1, cameraPose({0, 0, 1.2}, 0, 0));
  auto frame = std::make_shared<core::RgbdFrame>(*empty.rawAs<core::RgbdFrame>());
  std::fill(frame->depth.depth.begin(), frame->depth.depth.end(), std::nanf(""));
  empty.raw = frame;
  EXPECT_TRUE((*plugin)->process(empty).ok());
  EXPECT_TRUE(ctx.factors().empty());
  // A 2D map is refused at start.
  test::FakeMapperContext flat(2);
  auto p2 = PlaneLandmarksPlugin::create("planes", pluginOptions());
  EXPECT_FALSE((*p2)->start(flat).ok());
}

TEST(PlaneLandmarksPlugin, OptionsAreCheckedByTheSchema) {
  core::ParameterMap p;
  p.set("sensors", "rgbd");
  p.set("min_depth", 2.0);
  p.set("max_depth", 1.0);
  auto o = PlaneLandmarksPlugin::optionsFrom(p);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().find("max_depth"), std::string::npos) << o.error();
  core::ParameterMap q;
  q.set("sensors", "rgbd");
  q.set("max_angel_deg", 5.0);
  EXPECT_FALSE(PlaneLandmarksPlugin::optionsFrom(q).ok());
  PlaneLandmarksOptions bad = pluginOptions();
  bad.symbol = "x";
  EXPECT_FALSE(bad.validate().ok());
}

// ---- virtual measurements -----------------------------------------------------------

TEST(PlaneRelations, RulesFindEachRelationAndCanBeSwitchedOff) {
  const Eigen::Vector3d tilt =
      Eigen::AngleAxisd(3 * kDeg, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitX();
  const std::vector<std::pair<Key, Eigen::Vector4d>> planes = {
      {Key('p', 0), {0, 0, 1, 0}},                          // floor
      {Key('p', 1), {-tilt.x(), -tilt.y(), -tilt.z(), 3}},  // wall x = 3, 3 deg off
      {Key('p', 2), {1, 0, 0, 3}},                          // facing wall x = -3
      {Key('p', 3), {0, 0, 1, -0.02}},                      // another floor piece, 2 cm up
      {Key('p', 4), {std::cos(0.5), std::sin(0.5), 0, 1}},  // a wall at 28.6 deg: nothing
  };
  const std::vector<std::pair<Key, Eigen::Vector3d>> points = {{Key('l', 0), {1, 1, 0.01}},
                                                               {Key('l', 1), {1, 1, 1.0}}};
  PlaneRelationsOptions o;
  const auto rel = findRelations(planes, points, o);
  using T = LandmarkRelation::Type;
  auto has = [&](T t, Key a, Key b) {
    for (const auto& r : rel)
      if (r.type == t && r.a == a && r.b == b) return true;
    return false;
  };
  EXPECT_TRUE(has(T::kPerpendicular, Key('p', 0), Key('p', 1)));
  EXPECT_TRUE(has(T::kPerpendicular, Key('p', 0), Key('p', 2)));
  EXPECT_TRUE(has(T::kPerpendicular, Key('p', 0), Key('p', 4)));
  EXPECT_TRUE(has(T::kParallel, Key('p', 1), Key('p', 2)));
  EXPECT_TRUE(has(T::kCoplanar, Key('p', 0), Key('p', 3)));
  EXPECT_FALSE(has(T::kParallel, Key('p', 0), Key('p', 3)));  // coplanar replaces it
  EXPECT_FALSE(has(T::kPerpendicular, Key('p', 1), Key('p', 4)));
  EXPECT_FALSE(has(T::kParallel, Key('p', 1), Key('p', 4)));
  EXPECT_TRUE(has(T::kPointOnPlane, Key('l', 0), Key('p', 0)));
  EXPECT_EQ(std::count_if(rel.begin(), rel.end(),
                          [](const auto& r) { return r.type == T::kPointOnPlane; }),
            1);
  for (const auto& r : rel) {
    if (r.type == T::kParallel) {
      EXPECT_EQ(r.sign, -1.0);  // facing walls
    }
  }
  PlaneRelationsOptions off = o;
  off.perpendicular = false;
  off.point_on_plane = false;
  for (const auto& r : findRelations(planes, points, off)) {
    EXPECT_NE(r.type, T::kPerpendicular);
    EXPECT_NE(r.type, T::kPointOnPlane);
  }
  PlaneRelationsOptions tight = o;
  tight.angle_tolerance = 2 * kDeg;  // the 3 deg wall no longer qualifies
  const auto rel2 = findRelations(planes, points, tight);
  EXPECT_FALSE(std::any_of(rel2.begin(), rel2.end(), [](const LandmarkRelation& r) {
    return r.a == Key('p', 0) && r.b == Key('p', 1);
  }));
}

TEST(PlaneRelationsPlugin, ProposesRobustFactorsOncePerPair) {
  test::FakeMapperContext ctx(3);
  ASSERT_TRUE(ctx.addVariable(Key('p', 0), core::Variable::fromPlane3({0, 0, 1}, 0)).ok());
  ASSERT_TRUE(ctx.addVariable(Key('p', 1), core::Variable::fromPlane3({-1, 0, 0.02}, 3)).ok());
  ASSERT_TRUE(ctx.addVariable(Key('p', 2), core::Variable::fromPlane3({0, -1, 0}, 3)).ok());
  PlaneRelationsOptions o;
  o.sensors = {"rgbd"};
  o.parallel = false;
  auto plugin = PlaneRelationsPlugin::create("relations", o);
  ASSERT_TRUE(plugin.ok()) << plugin.error();
  ASSERT_TRUE((*plugin)->start(ctx).ok());
  core::Element tick;
  tick.sensor = "rgbd";
  ASSERT_TRUE((*plugin)->process(tick).ok());
  ASSERT_TRUE((*plugin)->process(tick).ok());
  const auto factors = ctx.factors();
  ASSERT_EQ(factors.size(), 3u);  // three perpendicular pairs, each once
  EXPECT_EQ((*plugin)->added(LandmarkRelation::Type::kPerpendicular), 3u);
  for (const auto& f : factors) {
    EXPECT_EQ(f.factor->typeName(), "PlanePerpendicular");
    EXPECT_EQ(f.factor->robustKernel().type(), core::RobustKernel::Type::kCauchy);
  }
  // A new plane parallel to p1 (switched off) and perpendicular to p0 and p2.
  ASSERT_TRUE(ctx.addVariable(Key('p', 3), core::Variable::fromPlane3({1, 0, 0}, 3)).ok());
  ASSERT_TRUE((*plugin)->process(tick).ok());
  EXPECT_EQ(ctx.factors().size(), 5u);
  EXPECT_EQ((*plugin)->added(LandmarkRelation::Type::kParallel), 0u);
}

TEST(LandmarksOutput, HullsAtTheOptimisedPosesAndJson) {
  core::MapSnapshot snap;
  const Pose3 T0, T1(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1, 0, 0));
  snap.estimates.insert(core::X(0), core::Variable::fromPose3(T0));
  snap.estimates.insert(core::X(1), core::Variable::fromPose3(T1));
  snap.estimates.insert(Key('p', 0), core::Variable::fromPlane3({0, 0, 1}, 1.0));  // z = -1
  snap.estimates.insert(Key('l', 0), core::Variable::fromPoint3({1, 2, 3}));
  auto attached = std::make_shared<std::vector<core::AttachedData>>();
  for (int i = 0; i < 2; ++i) {
    auto obs = std::make_shared<PlaneObservations>();
    PlaneFit f;
    f.normal = {0, 0, 1};
    f.d = 1.0;
    f.hull = {{0, 0, -1}, {1, 0, -1}, {1, 1, -1}, {0, 1, -1}};  // a 1 m square in the base frame
    obs->observations.push_back({Key('p', 0), f});
    if (i == 1) obs->observations.push_back({Key('p', 0), f});  // two segments of one frame
    attached->push_back({core::X(i), core::Timestamp::fromSeconds(i), "planes", obs});
  }
  snap.attached = attached;
  const auto map = buildPlaneMap(snap, 1);
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map[0].observations, 2u);  // poses
  EXPECT_EQ(map[0].measurements, 3u);
  EXPECT_NEAR(map[0].area, 2.0, 1e-9);  // the squares at x in [0, 1] and [1, 2]
  EXPECT_TRUE(buildPlaneMap(snap, 3).empty());
  const std::string json = landmarksJson(snap, 1);
  EXPECT_NE(json.find("\"key\": \"p0\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"observations\": 2"), std::string::npos) << json;
  EXPECT_NE(json.find("\"key\": \"l0\", \"position\": [1, 2, 3]"), std::string::npos) << json;
}

}  // namespace
}  // namespace omnimapper::plugins
