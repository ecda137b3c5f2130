// omnimapper::registration on generated scenes with known ground truth:
// seeded perturbations recovered in both directions for every method and
// kernel, the building blocks against brute force, degenerate scenes and
// bad input.
#include "omnimapper/registration/registration.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "omnimapper/registration/kd_tree.h"
#include "omnimapper/registration/local_geometry.h"
#include "omnimapper/registration/voxel_grid.h"
#include "omnimapper/registration/voxel_hash_map.h"

namespace omnimapper::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Isometry3d makePose(double x, double y, double z, double roll, double pitch, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(x, y, z);
  return T;
}

double translationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.inverse() * b).translation().norm();
}
double rotationError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd((a.inverse() * b).linear()).angle();
}

// `estimate` is within tol_t (m) of `truth` in translation and within tol_r
// (rad) in rotation (both strictly); the failure says both errors.
::testing::AssertionResult posesWithin(const Eigen::Isometry3d& estimate,
                                       const Eigen::Isometry3d& truth, double tol_t, double tol_r) {
  const double dt = translationError(estimate, truth);
  const double dr = rotationError(estimate, truth);
  if (dt < tol_t && dr < tol_r) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure()
         << "translation error " << dt << " m (limit " << tol_t << "), rotation error " << dr
         << " rad (limit " << tol_r << ")";
}

// `r` is a converged registration whose T_target_source is posesWithin() `truth`.
::testing::AssertionResult recovered(const core::Result<RegistrationResult>& r,
                                     const Eigen::Isometry3d& truth, double tol_t, double tol_r) {
  if (!r.ok()) return ::testing::AssertionFailure() << r.error();
  if (!r->converged) return ::testing::AssertionFailure() << "not converged";
  return posesWithin(r->T_target_source, truth, tol_t, tol_r);
}

// A room (floor, ceiling, four walls) with a box and a cylinder in it,
// sampled uniformly at random: enough structure to constrain all six
// degrees of freedom. Points in the room frame, 5 mm noise.
Points roomScene(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.005);
  Points pts;
  pts.reserve(n);
  while (pts.size() < n) {
    const double s = u(rng), t = u(rng);
    Eigen::Vector3d p;
    switch (static_cast<int>(u(rng) * 8.0)) {
      case 0:
        p = {-5 + 10 * s, -4 + 8 * t, 0.0};
        break;  // floor
      case 1:
        p = {-5 + 10 * s, -4 + 8 * t, 3.0};
        break;  // ceiling
      case 2:
        p = {-5.0, -4 + 8 * s, 3 * t};
        break;  // walls
      case 3:
        p = {5.0, -4 + 8 * s, 3 * t};
        break;
      case 4:
        p = {-5 + 10 * s, -4.0, 3 * t};
        break;
      case 5:
        p = {-5 + 10 * s, 4.0, 3 * t};
        break;
      case 6: {  // a 1 x 1.5 x 1 box top and two faces, rotated 30 deg
        const Eigen::Vector3d local =
            u(rng) < 0.5 ? Eigen::Vector3d(s, 1.5 * t, 1.0) : Eigen::Vector3d(s, 0.0, t);
        p = makePose(1.0, -1.0, 0.0, 0, 0, kPi / 6) * local;
        break;
      }
      default: {  // a cylinder of radius 0.4, height 2
        const double a = 2 * kPi * s;
        p = {-2.0 + 0.4 * std::cos(a), 1.5 + 0.4 * std::sin(a), 2.0 * t};
        break;
      }
    }
    pts.push_back(p + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
  }
  return pts;
}

PreparedCloud prepareOk(const Points& pts, Method method) {
  auto c = PreparedCloud::create(pts, PrepareOptions::forMethod(method), "cloud");
  EXPECT_TRUE(c.ok()) << c.error();
  return std::move(c).value();
}

RegistrationOptions optionsFor(Method method) {
  RegistrationOptions o;
  o.method = method;
  o.max_correspondence_distance = 1.0;
  o.max_iterations = 100;
  return o;
}

// ---------------------------------------------------------------- kernels

TEST(RobustKernelTest, WeightIsDerivativeOfCostOverResidual) {
  for (Kernel k : {Kernel::kNone, Kernel::kHuber, Kernel::kCauchy, Kernel::kGemanMcClure}) {
    EXPECT_DOUBLE_EQ(kernelWeight(k, 0.0, 0.5), 1.0) << toString(k);
    double previous = 2.0;
    for (double e : {0.1, 0.3, 0.7, 1.5, 4.0}) {
      const double h = 1e-6;
      const double derivative = (kernelCost(k, e + h, 0.5) - kernelCost(k, e - h, 0.5)) / (2 * h);
      EXPECT_NEAR(kernelWeight(k, e, 0.5), derivative / e, 1e-6) << toString(k) << " e=" << e;
      EXPECT_LE(kernelWeight(k, e, 0.5), previous) << toString(k);
      previous = kernelWeight(k, e, 0.5);
    }
  }
  EXPECT_LT(kernelWeight(Kernel::kGemanMcClure, 4.0, 0.5), kernelWeight(Kernel::kCauchy, 4.0, 0.5));
  auto k = parseKernel("geman_mcclure");
  ASSERT_TRUE(k.ok());
  EXPECT_EQ(*k, Kernel::kGemanMcClure);
  EXPECT_FALSE(parseKernel("tukey").ok());
}

// ------------------------------------------------------- building blocks

TEST(VoxelGridTest, OneCentroidPerVoxel) {
  const Points pts = {{0.1, 0.1, 0.1}, {0.3, 0.3, 0.3}, {1.2, 0.1, 0.1}, {-0.1, 0.1, 0.1}};
  const Points out = voxelDownsample(pts, 1.0);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_TRUE(out[0].isApprox(Eigen::Vector3d(0.2, 0.2, 0.2)));
  EXPECT_TRUE(out[1].isApprox(Eigen::Vector3d(1.2, 0.1, 0.1)));
  EXPECT_TRUE(out[2].isApprox(Eigen::Vector3d(-0.1, 0.1, 0.1)));  // floor(-0.1) = -1: its own voxel
  EXPECT_EQ(voxelDownsample(pts, 0.0).size(), pts.size());
  const Points room = roomScene(1, 20000);
  const Points coarse = voxelDownsample(room, 0.5);
  EXPECT_LT(coarse.size(), room.size() / 4);
  EXPECT_GT(coarse.size(), 100u);
}

TEST(KdTreeTest, MatchesBruteForce) {
  const Points pts = roomScene(2, 3000);
  const KdTree tree(pts);
  EXPECT_EQ(tree.size(), pts.size());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  for (int q = 0; q < 200; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), u(rng) * 0.3 + 1.5);
    std::vector<std::pair<double, std::size_t>> all;
    for (std::size_t i = 0; i < pts.size(); ++i) all.push_back({(pts[i] - query).squaredNorm(), i});
    std::sort(all.begin(), all.end());
    std::size_t index = 0;
    double d2 = 0.0;
    ASSERT_TRUE(tree.nearest(query, 1e9, &index, &d2));
    EXPECT_DOUBLE_EQ(d2, all[0].first);
    // Within a radius smaller than the nearest distance nothing is found.
    EXPECT_FALSE(tree.nearest(query, all[0].first * 0.5, &index, &d2));
    std::vector<std::size_t> idx;
    std::vector<double> dists;
    tree.knn(query, 7, &idx, &dists);
    ASSERT_EQ(idx.size(), 7u);
    for (std::size_t k = 0; k < 7; ++k) EXPECT_DOUBLE_EQ(dists[k], all[k].first);
  }
  const KdTree empty{Points{}};
  std::size_t index = 0;
  double d2 = 0.0;
  EXPECT_FALSE(empty.nearest(Eigen::Vector3d::Zero(), 1e9, &index, &d2));
}

TEST(LocalGeometryTest, PlanePointsGetThePlaneShape) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points pts;
  // A tilted plane z = 0.5 x + 2, viewed from the origin below it.
  for (int i = 0; i < 500; ++i) {
    const double x = u(rng), y = u(rng);
    pts.emplace_back(x, y, 0.5 * x + 2.0);
  }
  const KdTree tree(pts);
  const LocalGeometry g = estimateLocalGeometry(pts, tree, 20);
  const Eigen::Vector3d n_true = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();  // faces the origin
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_NEAR(g.normals[i].dot(n_true), 1.0, 1e-6);
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(g.covariances[i]);
    EXPECT_NEAR(es.eigenvalues()(0), 1e-3, 1e-9);
    EXPECT_NEAR(es.eigenvalues()(1), 1.0, 1e-9);
    EXPECT_NEAR(es.eigenvalues()(2), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(es.eigenvectors().col(0).dot(n_true)), 1.0, 1e-6);
  }
}

// ---------------------------------------------------- recovery (seeded)

struct Case {
  Method method;
  Kernel kernel;
  Solver solver;
};

class RecoveryTest : public ::testing::TestWithParam<Case> {};

// small_gicp's test pattern: random seeded ground truth, register the source
// onto the target and the target onto the source, check both against the
// truth. The clouds are independent samples of the scene (no exact point
// matches), so point-to-point gets a looser bound.
TEST_P(RecoveryTest, RecoversSeededPerturbationsInBothDirections) {
  const Case c = GetParam();
  const Points scene_a = roomScene(10, 8000);
  const Points scene_b = roomScene(11, 8000);
  const PreparedCloud target = prepareOk(scene_a, c.method);
  RegistrationOptions o = optionsFor(c.method);
  o.kernel = c.kernel;
  o.kernel_scale = c.method == Method::kGicp ? 3.0 : 0.1;
  o.solver = c.solver;
  const double tol_t = c.method == Method::kPointToPoint ? 0.03 : 0.01;
  const double tol_r = (c.method == Method::kPointToPoint ? 0.6 : 0.25) * kPi / 180;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> ut(-0.25, 0.25), ur(-0.1, 0.1);
  for (int trial = 0; trial < 4; ++trial) {
    const Eigen::Isometry3d T_target_source =
        makePose(ut(rng), ut(rng), ut(rng) * 0.4, ur(rng), ur(rng), ur(rng) * 1.5);
    // Source points are the scene seen from the source frame.
    const PreparedCloud source =
        prepareOk(transformPoints(T_target_source.inverse(), scene_b), c.method);
    auto fwd = align(target, source, Eigen::Isometry3d::Identity(), o);
    ASSERT_TRUE(recovered(fwd, T_target_source, tol_t, tol_r)) << "trial " << trial;
    EXPECT_GT(fwd->fitness, 0.95);
    EXPECT_LT(fwd->rmse, 0.15);  // independent samples ~0.1 m apart
    EXPECT_EQ(fwd->degenerate_directions, 0);

    auto inv = align(source, target, Eigen::Isometry3d::Identity(), o);
    ASSERT_TRUE(inv.ok()) << inv.error();
    EXPECT_TRUE(posesWithin(inv->T_target_source, T_target_source.inverse(), tol_t, tol_r));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Methods, RecoveryTest,
    ::testing::Values(Case{Method::kPointToPoint, Kernel::kNone, Solver::kGaussNewton},
                      Case{Method::kPointToPoint, Kernel::kHuber, Solver::kLevenbergMarquardt},
                      Case{Method::kPointToPlane, Kernel::kNone, Solver::kLevenbergMarquardt},
                      Case{Method::kPointToPlane, Kernel::kCauchy, Solver::kGaussNewton},
                      Case{Method::kGicp, Kernel::kNone, Solver::kLevenbergMarquardt},
                      Case{Method::kGicp, Kernel::kGemanMcClure, Solver::kGaussNewton},
                      Case{Method::kGicp, Kernel::kCauchy, Solver::kLevenbergMarquardt}),
    [](const ::testing::TestParamInfo<Case>& info) {
      return std::string(toString(info.param.method)) + "_" + toString(info.param.kernel) +
             (info.param.solver == Solver::kGaussNewton ? "_gn" : "_lm");
    });

// Two samples of the room, the second with every third point lifted
// 0.3-0.8 m off its surface (clutter), seen from a source frame T away.
struct ClutterPair {
  PreparedCloud target;
  PreparedCloud source;
};
ClutterPair clutterPair(const Eigen::Isometry3d& T, std::uint32_t clutter_seed) {
  const Points scene_a = roomScene(20, 6000);
  Points scene_b = roomScene(21, 6000);
  std::mt19937 rng(clutter_seed);
  std::uniform_real_distribution<double> off(0.3, 0.8);
  for (std::size_t i = 0; i < scene_b.size(); i += 3) scene_b[i].z() += off(rng);
  return {prepareOk(scene_a, Method::kGicp),
          prepareOk(transformPoints(T.inverse(), scene_b), Method::kGicp)};
}

TEST(RegistrationTest, RobustKernelRejectsOutliers) {
  // 30 % of the source replaced by clutter 0.3-0.8 m off the surfaces: the
  // Geman-McClure kernel keeps GICP on the truth, plain least squares is pulled.
  const Eigen::Isometry3d T = makePose(0.15, -0.1, 0.05, 0.02, -0.03, 0.08);
  const auto [target, source] = clutterPair(T, 5);
  RegistrationOptions o = optionsFor(Method::kGicp);
  o.kernel = Kernel::kGemanMcClure;
  o.kernel_scale = 2.0;
  auto robust = align(target, source, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(robust.ok());
  o.kernel = Kernel::kNone;
  auto plain = align(target, source, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(plain.ok());
  EXPECT_LT(translationError(robust->T_target_source, T), 0.01);
  EXPECT_LT(translationError(robust->T_target_source, T),
            translationError(plain->T_target_source, T));
}

TEST(RegistrationTest, InnerUpdatesReuseSearchesAndWarmupReachesTheNarrowKernel) {
  // The clutter scene from a 0.35 m / 10 deg guess. A narrow Cauchy kernel
  // (the benchmark's robust configuration) after an unweighted warm-up, with
  // up to 10 updates per search, lands on the truth with fewer searches than
  // updates; plain GICP with and without inner updates meets the same
  // fixed point.
  const Eigen::Isometry3d T = makePose(0.25, -0.2, 0.1, 0.05, -0.04, 0.15);
  const auto [target, source] = clutterPair(T, 6);
  RegistrationOptions o = optionsFor(Method::kGicp);
  o.solver = Solver::kGaussNewton;
  o.kernel = Kernel::kCauchy;
  o.kernel_scale = 0.25;
  o.kernel_warmup = true;
  o.max_inner_iterations = 10;
  o.reuse_distance = 1.0;
  auto robust = align(target, source, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(recovered(robust, T, 0.01, 0.2 * kPi / 180));
  EXPECT_LT(robust->iterations, robust->updates);

  RegistrationOptions plain = optionsFor(Method::kGicp);
  auto one = align(target, source, Eigen::Isometry3d::Identity(), plain);
  plain.max_inner_iterations = 10;
  auto ten = align(target, source, Eigen::Isometry3d::Identity(), plain);
  ASSERT_TRUE(one.ok() && ten.ok());
  EXPECT_EQ(one->iterations, one->updates);
  EXPECT_TRUE(one->converged && ten->converged);
  EXPECT_TRUE(posesWithin(one->T_target_source, ten->T_target_source, 2e-3, 0.05 * kPi / 180));

  RegistrationOptions bad = plain;
  bad.max_inner_iterations = 0;
  EXPECT_NE(bad.validate().message().find("max_inner_iterations"), std::string::npos);
  bad = plain;
  bad.reuse_distance = -1.0;
  EXPECT_NE(bad.validate().message().find("reuse_distance"), std::string::npos);
}

TEST(RegistrationTest, CovarianceShrinksWithMorePoints) {
  const Eigen::Isometry3d T = makePose(0.1, 0.05, 0.0, 0.0, 0.0, 0.05);
  double trace_small = 0.0, trace_large = 0.0;
  for (std::size_t n : {2000u, 16000u}) {
    const PreparedCloud target = prepareOk(roomScene(30, n), Method::kGicp);
    const PreparedCloud source =
        prepareOk(transformPoints(T.inverse(), roomScene(31, n)), Method::kGicp);
    auto r = align(target, source, Eigen::Isometry3d::Identity(), optionsFor(Method::kGicp));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->covariance.allFinite());
    EXPECT_TRUE(r->covariance.isApprox(r->covariance.transpose(), 1e-9));
    EXPECT_GT(r->covariance.diagonal().minCoeff(), 0.0);
    (n == 2000u ? trace_small : trace_large) = r->covariance.trace();
  }
  EXPECT_LT(trace_large, trace_small);
}

// ---------------------------------------------------------- degenerate

Points flatFloor(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  Points pts;
  for (std::size_t i = 0; i < n; ++i) pts.emplace_back(u(rng), u(rng), 0.0);
  return pts;
}

// Floor and two walls along x: nothing constrains motion along x. The walls
// stop 0.5 m above the floor so no k-nearest neighbourhood straddles a corner
// (corner normals are estimated tilted, which would observe x a little).
Points corridor(std::uint32_t seed, std::size_t n) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Points pts;
  for (std::size_t i = 0; i < n; ++i) {
    const double x = -10 + 20 * u(rng), s = u(rng);
    switch (i % 3) {
      case 0:
        pts.emplace_back(x, -1.0 + 2 * s, 0.0);
        break;
      case 1:
        pts.emplace_back(x, -1.5, 0.5 + 2 * s);
        break;
      default:
        pts.emplace_back(x, 1.5, 0.5 + 2 * s);
        break;
    }
  }
  return pts;
}

TEST(DegenerateTest, FlatFloorInflatesTheInPlaneCovariance) {
  const Eigen::Isometry3d T = makePose(0.2, 0.1, 0.05, 0.01, 0.0, 0.03);
  for (Method m : {Method::kPointToPlane, Method::kGicp, Method::kPointToPoint}) {
    const PreparedCloud target = prepareOk(flatFloor(40, 4000), m);
    const PreparedCloud source = prepareOk(transformPoints(T.inverse(), flatFloor(41, 4000)), m);
    auto r = align(target, source, Eigen::Isometry3d::Identity(), optionsFor(m));
    ASSERT_TRUE(r.ok()) << toString(m);
    EXPECT_TRUE(r->T_target_source.matrix().allFinite()) << toString(m);
    EXPECT_TRUE(r->covariance.allFinite()) << toString(m);
    // The observable part is recovered: height, roll, pitch.
    const Eigen::Isometry3d E = T.inverse() * r->T_target_source;
    EXPECT_NEAR(E.translation().z(), 0.0, 0.01) << toString(m);
    EXPECT_LT(std::abs(E.linear()(2, 0)) + std::abs(E.linear()(2, 1)), 0.01) << toString(m);
    if (m == Method::kPointToPoint) continue;  // its information cannot see sliding (header)
    const Eigen::Matrix<double, 6, 1> var = r->covariance.diagonal();
    // x, y (indices 0, 1) are hundreds of times less certain than z, and
    // yaw (5) than roll and pitch (3, 4): compared within the same unit.
    for (int free : {0, 1}) EXPECT_GT(var(free), 100.0 * var(2)) << toString(m);
    for (int fixed : {3, 4}) EXPECT_GT(var(5), 100.0 * var(fixed)) << toString(m);
    // GICP too: its plane covariances' in-plane weight is no information
    // (it once gave x, y and yaw sub-millimetre sigmas here).
    EXPECT_EQ(r->degenerate_directions, 3) << toString(m);
    EXPECT_NEAR(var(0), RegistrationOptions{}.degenerate_variance, 1.0) << toString(m);
  }
}

TEST(DegenerateTest, CorridorInflatesTheAlongAxisCovariance) {
  const Eigen::Isometry3d T = makePose(0.3, 0.05, 0.02, 0.0, 0.01, 0.02);
  for (Method m : {Method::kPointToPlane, Method::kGicp}) {
    const PreparedCloud target = prepareOk(corridor(50, 6000), m);
    const PreparedCloud source = prepareOk(transformPoints(T.inverse(), corridor(51, 6000)), m);
    auto r = align(target, source, Eigen::Isometry3d::Identity(), optionsFor(m));
    ASSERT_TRUE(r.ok());
    EXPECT_TRUE(r->T_target_source.matrix().allFinite());
    const Eigen::Isometry3d E = T.inverse() * r->T_target_source;
    EXPECT_NEAR(E.translation().y(), 0.0, 0.01) << toString(m);
    EXPECT_NEAR(E.translation().z(), 0.0, 0.01) << toString(m);
    const Eigen::Matrix<double, 6, 1> var = r->covariance.diagonal();
    for (int fixed : {1, 2}) EXPECT_GT(var(0), 100.0 * var(fixed)) << toString(m);
    EXPECT_EQ(r->degenerate_directions, 1) << toString(m);
    EXPECT_GT(var(0), 0.5 * RegistrationOptions{}.degenerate_variance) << toString(m);
  }
}

// ------------------------------------------------------------ bad input

TEST(BadInputTest, EmptyTinyAndNanCloudsAreClearErrors) {
  const PrepareOptions o = PrepareOptions::forMethod(Method::kGicp);
  auto empty = PreparedCloud::create({}, o, "source");
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.error(), "source: the cloud is empty");

  auto tiny = PreparedCloud::create(Points(5, Eigen::Vector3d(1, 2, 3)), o, "target");
  ASSERT_FALSE(tiny.ok());
  EXPECT_NE(tiny.error().find("target: only 5 finite points"), std::string::npos) << tiny.error();
  EXPECT_NE(tiny.error().find("at least 20"), std::string::npos) << tiny.error();

  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto all_nan = PreparedCloud::create(Points(50, Eigen::Vector3d(nan, 0, 0)), o, "scan.pcd");
  ASSERT_FALSE(all_nan.ok());
  EXPECT_EQ(all_nan.error(), "scan.pcd: all 50 points are NaN or infinite");

  // NaN-laden but usable: filtered, counted, registered.
  Points scene = roomScene(60, 5000);
  Points laden = scene;
  for (std::size_t i = 0; i < laden.size(); i += 4) laden[i] = Eigen::Vector3d(nan, 1.0, nan);
  laden.push_back(Eigen::Vector3d(std::numeric_limits<double>::infinity(), 0, 0));
  auto source = PreparedCloud::create(laden, o, "source");
  ASSERT_TRUE(source.ok()) << source.error();
  EXPECT_EQ(source->droppedNan(), 1251u);
  EXPECT_EQ(source->size(), 3750u);
  const PreparedCloud target = prepareOk(roomScene(61, 5000), Method::kGicp);
  auto r = align(target, *source, makePose(0.05, 0, 0, 0, 0, 0.01), optionsFor(Method::kGicp));
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r->T_target_source.translation().norm(), 0.01);
  EXPECT_EQ(r->num_source, 3750u);
}

TEST(BadInputTest, MissingGeometryAndBadOptionsAreErrors) {
  const Points scene = roomScene(70, 2000);
  const PreparedCloud plain = prepareOk(scene, Method::kPointToPoint);
  auto r = align(plain, plain, Eigen::Isometry3d::Identity(), optionsFor(Method::kGicp));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("covariances"), std::string::npos);
  r = align(plain, plain, Eigen::Isometry3d::Identity(), optionsFor(Method::kPointToPlane));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("normals"), std::string::npos);
  RegistrationOptions o = optionsFor(Method::kPointToPoint);
  o.max_correspondence_distance = -1.0;
  r = align(plain, plain, Eigen::Isometry3d::Identity(), o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("max_correspondence_distance"), std::string::npos);
  o = optionsFor(Method::kPointToPoint);
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(align(plain, plain, bad, o).ok());
  // Far apart: no correspondences at all is an outcome, not an error.
  auto far = align(plain, plain, makePose(100, 0, 0, 0, 0, 0), o);
  ASSERT_TRUE(far.ok());
  EXPECT_FALSE(far->converged);
  EXPECT_EQ(far->num_inliers, 0u);
  EXPECT_EQ(far->fitness, 0.0);
  EXPECT_EQ(far->degenerate_directions, 6);
  EXPECT_TRUE(far->covariance.allFinite());
}

// ------------------------------------------------------- voxel hash map

TEST(VoxelHashMapTest, CapsVoxelsCropsRangeAndFindsNearest) {
  VoxelHashMapOptions o;
  o.voxel_size = 0.5;
  o.max_points_per_voxel = 3;
  o.max_range = 4.0;
  ASSERT_TRUE(o.validate().ok());
  VoxelHashMap map(o);
  map.add(Points(10, Eigen::Vector3d(0.1, 0.1, 0.1)));
  EXPECT_EQ(map.size(), 3u);
  EXPECT_EQ(map.numVoxels(), 1u);
  const Points scene = roomScene(80, 4000);
  map.clear();
  map.add(scene);
  Eigen::Vector3d p;
  double d2 = 0.0;
  std::mt19937 rng(81);
  std::uniform_real_distribution<double> u(-4.5, 4.5);
  const Points stored = map.points();
  EXPECT_EQ(stored.size(), map.size());
  for (int q = 0; q < 100; ++q) {
    const Eigen::Vector3d query(u(rng), u(rng), 0.2);
    double best = std::numeric_limits<double>::max();
    for (const auto& s : stored) best = std::min(best, (s - query).squaredNorm());
    const bool found = map.nearest(query, 0.25, &p, &d2);
    EXPECT_EQ(found, best <= 0.25);
    if (found) {
      EXPECT_DOUBLE_EQ(d2, best);
    }
  }
  map.removeFarFrom(Eigen::Vector3d(5.0, 0.0, 0.0));
  // Whole voxels go, judged by their first point: the rest lie within a voxel diagonal.
  for (const auto& s : map.points()) {
    EXPECT_LE((s - Eigen::Vector3d(5, 0, 0)).norm(), 4.0 + 0.5 * std::sqrt(3.0));
  }
  EXPECT_LT(map.size(), stored.size());
  VoxelHashMapOptions bad;
  bad.voxel_size = 0.0;
  EXPECT_FALSE(bad.validate().ok());
}

TEST(VoxelHashMapTest, AlignToMapRecoversPose) {
  VoxelHashMapOptions mo;
  mo.voxel_size = 0.5;
  mo.max_points_per_voxel = 20;
  mo.max_range = 50.0;
  VoxelHashMap map(mo);
  map.add(roomScene(90, 20000));
  const Eigen::Isometry3d T = makePose(0.12, -0.08, 0.03, 0.01, -0.02, 0.04);
  const Points source = voxelDownsample(transformPoints(T.inverse(), roomScene(91, 8000)), 0.1);
  RegistrationOptions o;
  o.method = Method::kPointToPoint;
  o.solver = Solver::kGaussNewton;
  o.max_correspondence_distance = 0.5;
  o.kernel = Kernel::kGemanMcClure;
  o.kernel_scale = 0.1;
  o.max_iterations = 100;
  auto r = alignToMap(map, source, Eigen::Isometry3d::Identity(), o);
  ASSERT_TRUE(recovered(r, T, 0.02, 0.5 * kPi / 180));
  o.method = Method::kGicp;
  EXPECT_FALSE(alignToMap(map, source, Eigen::Isometry3d::Identity(), o).ok());
  o.method = Method::kPointToPoint;
  EXPECT_FALSE(alignToMap(VoxelHashMap(mo), source, Eigen::Isometry3d::Identity(), o).ok());
  EXPECT_FALSE(
      alignToMap(map, Points(3, Eigen::Vector3d::Zero()), Eigen::Isometry3d::Identity(), o).ok());
}

TEST(VoxelHashMapTest, PlanarVoxelsKeepTheirNormal) {
  VoxelHashMapOptions o;
  o.voxel_size = 1.0;
  o.normals = true;
  ASSERT_TRUE(o.validate().ok());
  VoxelHashMap map(o);
  // A tilted plane in voxel (0,0,0), a line in voxel (3,0,0), four points of
  // a plane in voxel (6,0,0) (too few for a normal).
  const Eigen::Vector3d n = Eigen::Vector3d(0.1, -0.2, 1.0).normalized();
  const Eigen::Vector3d c(0.5, 0.5, 0.5);
  const Eigen::Vector3d u = n.cross(Eigen::Vector3d::UnitX()).normalized(), v = n.cross(u);
  Points plane, line, few;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) plane.push_back(c + (0.08 * (i - 2)) * u + (0.08 * (j - 2)) * v);
    line.push_back(Eigen::Vector3d(3.1 + 0.15 * i, 0.5, 0.5));
  }
  for (int i = 0; i < 4; ++i)
    few.push_back(Eigen::Vector3d(6.2 + 0.1 * (i % 2), 0.3 + 0.1 * (i / 2), 0.5));
  map.add(plane);
  map.add(line);
  map.add(few);
  Eigen::Vector3d p, normal;
  double d2 = 0.0;
  ASSERT_TRUE(map.nearest(c + 0.01 * n, 0.25, &p, &d2, &normal));
  EXPECT_NEAR(std::abs(normal.dot(n)), 1.0, 1e-9);
  ASSERT_TRUE(map.nearest(Eigen::Vector3d(3.3, 0.5, 0.6), 0.25, &p, &d2, &normal));
  EXPECT_TRUE(normal.isZero());
  ASSERT_TRUE(map.nearest(Eigen::Vector3d(6.2, 0.3, 0.5), 0.25, &p, &d2, &normal));
  EXPECT_TRUE(normal.isZero());
  // Without normals the map reports none, and point_to_plane refuses it.
  o.normals = false;
  VoxelHashMap plain(o);
  plain.add(plane);
  ASSERT_TRUE(plain.nearest(c, 0.25, &p, &d2, &normal));
  EXPECT_TRUE(normal.isZero());
  RegistrationOptions ro;
  ro.method = Method::kPointToPlane;
  auto r = alignToMap(plain, plane, Eigen::Isometry3d::Identity(), ro, 5);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().find("normals"), std::string::npos);
  o.planarity_ratio = 1.0;
  EXPECT_FALSE(o.validate().ok());
}

// A spinning lidar 1.8 m above flat ground, driving along +x in 0.2 m steps:
// its ground rings (elevations -15..-3 deg) move with it, and posts every 5 m
// fix x. In the map the ground has only been seen behind the sensor's current
// rings, so point-to-point residuals pull a scan back; point-to-plane ones on
// planar voxels fix only height, roll and pitch.
TEST(VoxelHashMapTest, PointToPlaneIsUnbiasedOnGroundRings) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.1, 0.1);
  const auto scanAt = [&](double x) {
    Points scan;  // sensor frame
    const double kDeg = kPi / 180.0;
    for (int e = -15; e <= -3; e += 2) {
      const double range = 1.8 / std::tan(-e * kDeg);
      for (double a = 0.0; a < 360.0; a += 0.2) {
        scan.emplace_back(range * std::cos(a * kDeg), range * std::sin(a * kDeg), -1.8);
      }
    }
    for (int k = -4; k <= 8; ++k) {  // posts every 5 m, 6 m to both sides
      for (double side : {-6.0, 6.0}) {
        for (double h = 0.1; h < 4.0; h += 0.1) {
          scan.emplace_back(5.0 * k + 0.05 * jitter(rng) - x, side, h - 1.8);
        }
      }
    }
    return scan;
  };
  const auto forwardError = [&](Method method) {
    VoxelHashMapOptions mo;
    mo.voxel_size = 1.0;
    mo.normals = method == Method::kPointToPlane;
    VoxelHashMap map(mo);
    const double step = 0.2;
    for (int i = 0; i < 10; ++i) {
      map.add(transformPoints(makePose(step * i, 0, 0, 0, 0, 0),
                              voxelDownsample(scanAt(step * i), 0.5)));
    }
    const double truth = step * 10;
    RegistrationOptions o;
    o.method = method;
    o.solver = Solver::kGaussNewton;
    o.max_correspondence_distance = 1.0;
    o.kernel = Kernel::kGemanMcClure;
    o.kernel_scale = 0.3;
    o.max_iterations = 100;
    o.translation_epsilon = o.rotation_epsilon = 1e-5;
    auto r = alignToMap(map, voxelDownsample(scanAt(truth), 1.5),
                        makePose(truth - 0.1, 0, 0, 0, 0, 0), o);
    EXPECT_TRUE(r.ok());
    return r.ok() ? r->T_target_source.translation().x() - truth : 1e9;
  };
  const double p2p = forwardError(Method::kPointToPoint);
  const double p2pl = forwardError(Method::kPointToPlane);
  // Measured: point_to_point -0.16 m, point_to_plane -0.06 m. What is left
  // comes from voxels that hold one ring's arc only (a line: no normal, so
  // point-to-point there).
  EXPECT_LT(p2p, -0.1) << "the ring bias: short by 8 % of the 2 m driven";
  EXPECT_LT(std::abs(p2pl), 0.5 * std::abs(p2p)) << "point_to_point: " << p2p;
}

}  // namespace
}  // namespace omnimapper::registration
