// The 2D scan matcher (issue 5) on simulated scans: a world of line segments
// (rooms, boxes, pillars) ray-cast by a planar laser with Gaussian range noise
// and random-range outliers, all with fixed seeds and known ground truth.
//   - scan2d: the correlative search + point-to-line ICP recover known
//     offsets; degenerate scans report it; the closed-form step is exact.
//   - ScanMatcher2dPlugin with a Mapper and the Ceres backend: loop closure
//     on a drifting-odometry loop; parameter validation; bad input.
#include "omnimapper/plugins/scan_matcher_2d.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "ceres_mapper.h"
#include "omnimapper/backend/ceres_backend.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/mapper/mapper.h"
#include "omnimapper/plugins/odometry_plugin.h"
#include "omnimapper/plugins/scan_matching_2d.h"
#include "omnimapper/plugins/trajectory_output.h"
#include "omnimapper/core/data/pose_track.h"

namespace omnimapper::plugins {
namespace {

using core::Pose2;
using core::Timestamp;
using ::testing::HasSubstr;
namespace s2 = scan2d;

constexpr double kDeg = M_PI / 180.0;

// ---- simulation ------------------------------------------------------------------

struct Segment {
  Eigen::Vector2d a, b;
};

struct World {
  std::vector<Segment> segments;

  void wall(double x0, double y0, double x1, double y1) {
    segments.push_back({{x0, y0}, {x1, y1}});
  }
  void box(double x0, double y0, double x1, double y1) {
    wall(x0, y0, x1, y0);
    wall(x1, y0, x1, y1);
    wall(x1, y1, x0, y1);
    wall(x0, y1, x0, y0);
  }
  // A round pillar as a regular polygon.
  void pillar(double cx, double cy, double radius, int sides = 12) {
    for (int k = 0; k < sides; ++k) {
      const double a0 = 2.0 * M_PI * k / sides, a1 = 2.0 * M_PI * (k + 1) / sides;
      wall(cx + radius * std::cos(a0), cy + radius * std::sin(a0), cx + radius * std::cos(a1),
           cy + radius * std::sin(a1));
    }
  }
  // Distance along the ray from o in direction angle to the nearest segment; inf if none.
  double cast(const Eigen::Vector2d& o, double angle) const {
    const Eigen::Vector2d d(std::cos(angle), std::sin(angle));
    double best = std::numeric_limits<double>::infinity();
    for (const Segment& s : segments) {
      const Eigen::Vector2d e = s.b - s.a;
      const double den = d.x() * (-e.y()) - d.y() * (-e.x());  // det[d, -e]
      if (std::abs(den) < 1e-12) continue;
      const Eigen::Vector2d w = s.a - o;
      const double t = (w.x() * (-e.y()) - w.y() * (-e.x())) / den;
      const double u = (d.x() * w.y() - d.y() * w.x()) / den;
      if (t > 1e-9 && u >= 0.0 && u <= 1.0 && t < best) best = t;
    }
    return best;
  }
};

struct Laser {
  int beams = 361;
  double start_angle = -M_PI / 2;
  double increment = M_PI / 360;  // 361 beams over 180 deg
  double max_range = 30.0;
  double sigma = 0.01;     ///< Gaussian range noise, m
  double outliers = 0.10;  ///< fraction of beams with a random range

  static Laser fullCircle(double max_range) {
    Laser l;
    l.beams = 360;
    l.start_angle = -M_PI;
    l.increment = 2.0 * M_PI / 360;
    l.max_range = max_range;
    return l;
  }
};

std::shared_ptr<core::LaserScan> simulate(const World& world, const Pose2& T_world_laser,
                                          const Laser& laser, std::mt19937& rng) {
  auto scan = std::make_shared<core::LaserScan>();
  scan->start_angle = laser.start_angle;
  scan->angle_increment = laser.increment;
  scan->min_range = 0.05;
  scan->max_range = laser.max_range;
  std::normal_distribution<double> noise(0.0, laser.sigma);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_real_distribution<double> random_range(0.1, laser.max_range);
  for (int i = 0; i < laser.beams; ++i) {
    const double a = T_world_laser.theta() + laser.start_angle + i * laser.increment;
    double r = world.cast(T_world_laser.translation(), a);
    // Draw every random number for every beam, so one seed gives one noise
    // pattern whatever the geometry.
    const double n = laser.sigma > 0.0 ? noise(rng) : 0.0;
    const bool outlier = unit(rng) < laser.outliers;
    const double rr = random_range(rng);
    if (r >= laser.max_range) {
      r = laser.max_range;  // no return
    } else {
      r += n;
    }
    if (outlier) r = rr;
    scan->ranges.push_back(static_cast<float>(r));
  }
  return scan;
}

// A 10 x 8 m room with boxes and pillars.
World room() {
  World w;
  w.box(0.0, 0.0, 10.0, 8.0);
  w.box(2.0, 2.0, 2.8, 2.6);
  w.box(6.5, 5.0, 7.5, 5.6);
  w.box(7.0, 1.0, 7.4, 1.8);
  w.box(0.0, 6.5, 1.2, 8.0);  // a cupboard in the corner
  w.pillar(3.5, 6.0, 0.2);
  w.pillar(5.2, 2.2, 0.15);
  w.pillar(8.6, 3.6, 0.25);
  return w;
}

// Points the way the plugin makes them (default options: 5 cm voxels).
s2::Points pointsOf(const core::LaserScan& scan) {
  return s2::voxelDownsample(s2::scanToPoints(scan, 0.1, 30.0), 0.05);
}

double angleError(double a, double b) { return std::abs(std::remainder(a - b, 2.0 * M_PI)); }

s2::CorrelativeOptions searchWindow() {
  s2::CorrelativeOptions o;
  o.linear_window = 0.6;
  o.angular_window = 25.0 * kDeg;
  return o;
}

// Correlative search then point-to-line ICP, as the plugin does.
s2::MatchResult match(const s2::Points& ref, const s2::Points& src, const Pose2& guess) {
  const s2::CorrelativeOptions so = searchWindow();
  const s2::CorrelativeGrid grid(ref, so, so.linear_window);
  const s2::CorrelativeResult cr = s2::correlativeSearch(grid, src, guess);
  EXPECT_TRUE(cr.ok);
  const s2::ReferenceCloud cloud(ref, 0.25);
  s2::MatchResult m =
      s2::icpPointToLine(cloud, src, cr.ok ? cr.T_ref_src : guess, s2::IcpOptions{});
  m.score = cr.score;
  return m;
}

// Scans of `w` from T_world_ref = A (the reference) and from A * delta (the
// source), simulated in that order with `rng`'s noise.
struct ScanPair {
  s2::Points ref, src;
};
ScanPair scanPair(const World& w, const Pose2& A, const Pose2& delta, std::mt19937& rng) {
  ScanPair scans;
  scans.ref = pointsOf(*simulate(w, A, Laser{}, rng));
  scans.src = pointsOf(*simulate(w, A * delta, Laser{}, rng));
  return scans;
}

// match() of the scan from A * delta onto the scan from A (scanPair), from the identity.
s2::MatchResult matchMotion(const World& w, const Pose2& A, const Pose2& delta, std::mt19937& rng) {
  const ScanPair scans = scanPair(w, A, delta, rng);
  return match(scans.ref, scans.src, Pose2());
}

bool symmetricPositiveDefinite(const Eigen::Matrix3d& C) {
  if (!(C - C.transpose()).isZero(1e-12 * std::max(1.0, C.norm()))) return false;
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(C).eigenvalues().minCoeff() > 0.0;
}

// ---- 1. known transforms ------------------------------------------------------

struct Offset {
  double x, y, theta_deg;
};

void expectRecovers(const Offset& off, unsigned seed) {
  SCOPED_TRACE("offset (" + std::to_string(off.x) + ", " + std::to_string(off.y) + ", " +
               std::to_string(off.theta_deg) + " deg), seed " + std::to_string(seed));
  const World w = room();
  std::mt19937 rng(seed);
  const Pose2 A(4.5, 4.0, 0.3);                           // T_world_ref
  const Pose2 delta(off.x, off.y, off.theta_deg * kDeg);  // T_ref_src, the truth
  const auto [ref, src] = scanPair(w, A, delta, rng);
  // Both directions: src onto ref from the identity, and ref onto src.
  for (const bool forward : {true, false}) {
    const Pose2 truth = forward ? delta : delta.inverse();
    const s2::MatchResult m = forward ? match(ref, src, Pose2()) : match(src, ref, Pose2());
    ASSERT_TRUE(m.ok) << m.failure;
    EXPECT_LT((m.T_ref_src.translation() - truth.translation()).norm(), 0.01)
        << (forward ? "forward " : "backward ") << m.T_ref_src.toString() << " vs "
        << truth.toString();
    EXPECT_LT(angleError(m.T_ref_src.theta(), truth.theta()), 0.2 * kDeg)
        << (forward ? "forward " : "backward ") << m.T_ref_src.toString() << " vs "
        << truth.toString();
    EXPECT_FALSE(m.degenerate);
    EXPECT_GT(m.inlier_fraction, 0.6);
    EXPECT_TRUE(symmetricPositiveDefinite(m.covariance));
  }
}

TEST(ScanMatching2dTest, RecoversKnownOffsetsAtTheCornersOfTheRange) {
  unsigned seed = 100;
  for (double sx : {-1.0, 1.0}) {
    for (double sy : {-1.0, 1.0}) {
      for (double st : {-1.0, 1.0}) expectRecovers({0.5 * sx, 0.5 * sy, 20.0 * st}, seed++);
    }
  }
  // Pure translation and pure rotation at the limits.
  expectRecovers({0.5, 0.0, 0.0}, seed++);
  expectRecovers({0.0, -0.5, 0.0}, seed++);
  expectRecovers({0.0, 0.0, 20.0}, seed++);
  expectRecovers({0.0, 0.0, -20.0}, seed++);
}

TEST(ScanMatching2dTest, RecoversRandomOffsetsWithNoiseAndOutliers) {
  std::mt19937 pick(7);
  std::uniform_real_distribution<double> radius(0.0, 0.5), dir(-M_PI, M_PI), yaw(-20.0, 20.0);
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const double r = radius(pick), a = dir(pick);
    expectRecovers({r * std::cos(a), r * std::sin(a), yaw(pick)}, seed);
  }
}

// ---- 2. degenerate and empty scans ----------------------------------------------

TEST(ScanMatching2dTest, CorridorIsDegenerateWithAHugeVarianceAlongTheAxis) {
  World corridor;  // along x, 2 m wide; the ends are far beyond the 30 m max range
  corridor.wall(-200.0, -1.0, 200.0, -1.0);
  corridor.wall(-200.0, 1.0, 200.0, 1.0);
  for (unsigned seed : {1u, 2u, 3u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(seed);
    const Pose2 delta(0.3, -0.08, 3.0 * kDeg);
    const s2::MatchResult m = matchMotion(corridor, Pose2(0.0, 0.1, 0.0), delta, rng);
    ASSERT_TRUE(m.ok) << m.failure;
    EXPECT_TRUE(m.degenerate);
    EXPECT_TRUE(symmetricPositiveDefinite(m.covariance));
    // Along the corridor (x of the reference frame): no information. The
    // largest principal axis of the covariance is huge and along x.
    EXPECT_GT(std::sqrt(m.covariance(0, 0)), 1.0) << "\n" << m.covariance;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.covariance);
    EXPECT_GT(std::sqrt(es.eigenvalues()(2)), 1.0);
    EXPECT_GT(std::abs(es.eigenvectors()(0, 2)), 0.99) << "\n" << es.eigenvectors();
    // Across and in rotation: well constrained (the information, i.e. the
    // sigma with the free axis held; the marginals are inflated by the
    // noise-induced tilt of the estimated free axis), and right.
    const Eigen::Matrix3d information = m.covariance.inverse();
    EXPECT_LT(1.0 / std::sqrt(information(1, 1)), 0.01) << "\n" << m.covariance;
    EXPECT_LT(1.0 / std::sqrt(information(2, 2)), 0.2 * kDeg) << "\n" << m.covariance;
    EXPECT_LT(std::sqrt(es.eigenvalues()(1)), 0.05) << "\n" << m.covariance;
    EXPECT_NEAR(m.T_ref_src.y(), delta.y(), 0.01);
    EXPECT_LT(angleError(m.T_ref_src.theta(), delta.theta()), 0.2 * kDeg);
  }
}

// The degeneracy test compares eigenvalues with rotation measured at 1 m, so
// long beams weigh rotation up; a well-constrained hall seen to 25 m must
// still not be called degenerate (its covariance would be inflated).
TEST(ScanMatching2dTest, ALargeHallWithLongBeamsIsNotDegenerate) {
  World hall;
  hall.box(-20.0, -15.0, 25.0, 15.0);
  hall.box(3.0, 4.0, 4.0, 5.0);
  hall.box(-6.0, -8.0, -5.0, -6.5);
  hall.pillar(10.0, -3.0, 0.3);
  std::mt19937 rng(31);
  const Pose2 delta(0.2, -0.1, 4.0 * kDeg);
  const s2::MatchResult m = matchMotion(hall, Pose2(0.0, 0.0, 0.2), delta, rng);
  ASSERT_TRUE(m.ok) << m.failure;
  EXPECT_FALSE(m.degenerate);
  EXPECT_LT(std::sqrt(m.covariance.topLeftCorner<2, 2>().eigenvalues().real().maxCoeff()), 0.05)
      << m.covariance;
  EXPECT_LT((m.T_ref_src.translation() - delta.translation()).norm(), 0.01);
  EXPECT_LT(angleError(m.T_ref_src.theta(), delta.theta()), 0.2 * kDeg);
}

TEST(ScanMatching2dTest, FewerThanTenPointsIsAFailureWithAReason) {
  std::mt19937 rng(3);
  const World w = room();
  const s2::Points ref = pointsOf(*simulate(w, Pose2(4.5, 4.0, 0.3), Laser{}, rng));
  const s2::ReferenceCloud cloud(ref, 0.25);
  s2::Points few(ref.begin(), ref.begin() + 9);
  const s2::MatchResult m = s2::icpPointToLine(cloud, few, Pose2(0.1, 0.0, 0.0), s2::IcpOptions{});
  EXPECT_FALSE(m.ok);
  EXPECT_THAT(m.failure, HasSubstr("9 points, fewer than 10"));
  EXPECT_TRUE(m.T_ref_src.isApprox(Pose2(0.1, 0.0, 0.0)));  // the guess

  // A reference with too few line-like points fails too.
  const s2::ReferenceCloud tiny(few, 0.25);
  const s2::MatchResult t = s2::icpPointToLine(tiny, ref, Pose2(), s2::IcpOptions{});
  EXPECT_FALSE(t.ok);
  EXPECT_THAT(t.failure, HasSubstr("reference has"));
}

TEST(ScanMatching2dTest, AllBeamsAtMaxRangeIsAFailure) {
  World empty;  // nothing within range
  empty.box(-100.0, -100.0, 100.0, 100.0);
  std::mt19937 rng(4);
  Laser laser;
  laser.outliers = 0.0;
  const auto scan = simulate(empty, Pose2(), laser, rng);
  EXPECT_EQ(scan->numValid(), 0u);
  const s2::Points src = pointsOf(*scan);
  EXPECT_TRUE(src.empty());
  const World w = room();
  const s2::Points ref = pointsOf(*simulate(w, Pose2(4.5, 4.0, 0.3), Laser{}, rng));
  const s2::CorrelativeGrid grid(ref, searchWindow(), 0.6);
  EXPECT_FALSE(s2::correlativeSearch(grid, src, Pose2()).ok);
  const s2::MatchResult m =
      s2::icpPointToLine(s2::ReferenceCloud(ref, 0.25), src, Pose2(), s2::IcpOptions{});
  EXPECT_FALSE(m.ok);
  EXPECT_THAT(m.failure, HasSubstr("0 points"));
}

// ---- 3. the closed-form step ---------------------------------------------------

// Short sticks (3 collinear points 1 cm apart, so each has an exact normal)
// in random orientations, 0.5 m or more apart: from a guess a few cm and
// degrees off, every source point finds a point of its own stick, whose line
// passes exactly through the true position. One closed-form solve must then
// land on the truth (a Gauss-Newton step would be off by about the square of
// the guess error, 1e-4 here). The guess is kept within 1 cm / 0.5 deg
// because the solver's Tikhonov term (mu = 1e-9 trace) pulls the one-step
// answer towards the guess by ~1e-9 x the guess error x the conditioning:
// from 4 cm / 2 deg off the error is 1.3e-9.
TEST(ScanMatching2dTest, OneClosedFormSolveIsExactOnExactCorrespondences) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> orientation(-M_PI, M_PI), jitter(-0.1, 0.1);
  s2::Points ref, centres;
  for (int ix = -3; ix <= 3; ++ix) {
    for (int iy = -3; iy <= 3; ++iy) {
      const Eigen::Vector2d c(0.6 * ix + jitter(rng), 0.6 * iy + jitter(rng));
      const double a = orientation(rng);
      const Eigen::Vector2d d(std::cos(a), std::sin(a));
      for (int k = -1; k <= 1; ++k) ref.push_back(c + 0.01 * k * d);
      centres.push_back(c);
    }
  }
  const Pose2 truth(1.3, -0.7, 100.0 * kDeg);  // T_ref_src
  const s2::Points src = s2::transform(truth.inverse(), centres);
  const s2::ReferenceCloud cloud(ref, 0.25);
  ASSERT_EQ(cloud.numWithNormal(), ref.size());
  s2::IcpOptions one;
  one.max_iterations = 1;
  one.trim_fraction = 1.0;
  const Pose2 guess = truth * Pose2(0.01, -0.01, 0.5 * kDeg);
  const s2::MatchResult m = s2::icpPointToLine(cloud, src, guess, one);
  ASSERT_TRUE(m.ok) << m.failure;
  EXPECT_EQ(m.iterations, 1);
  EXPECT_EQ(m.correspondences, static_cast<int>(src.size()));
  EXPECT_TRUE(m.T_ref_src.isApprox(truth, 1e-9))
      << "error " << truth.localCoordinates(m.T_ref_src).transpose();
  EXPECT_LT(m.rms_residual, 1e-9);
  EXPECT_TRUE(symmetricPositiveDefinite(m.covariance)) << m.covariance;
}

// A noise-free scan and its own points moved by a large rotation (exact
// correspondences by construction: only points that have a normal), from a
// good guess, with the default options: converges to 1e-9.
TEST(ScanMatching2dTest, NoiseFreeScanConvergesExactlyUnderALargeRotation) {
  std::mt19937 rng(12);
  Laser clean;
  clean.sigma = 0.0;
  clean.outliers = 0.0;
  const World w = room();
  const s2::Points ref =
      s2::scanToPoints(*simulate(w, Pose2(4.5, 4.0, 0.3), clean, rng), 0.1, 30.0);
  const s2::ReferenceCloud cloud(ref, 0.25);
  s2::Points with_normal;
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    if (cloud.hasNormal(i)) with_normal.push_back(cloud.points()[i]);
  }
  ASSERT_GT(with_normal.size(), 200u);
  const Pose2 truth(-2.0, 3.0, -135.0 * kDeg);
  const s2::Points src = s2::transform(truth.inverse(), with_normal);
  const s2::MatchResult m =
      s2::icpPointToLine(cloud, src, truth * Pose2(0.003, -0.002, 0.1 * kDeg), s2::IcpOptions{});
  ASSERT_TRUE(m.ok) << m.failure;
  EXPECT_TRUE(m.T_ref_src.isApprox(truth, 1e-9))
      << m.T_ref_src.toString() << " vs " << truth.toString();
  EXPECT_LT(m.rms_residual, 1e-9);
  EXPECT_FALSE(m.degenerate);
  EXPECT_DOUBLE_EQ(m.inlier_fraction, 1.0);
  EXPECT_TRUE(symmetricPositiveDefinite(m.covariance)) << m.covariance;
  // A perfect fit: the covariance is the floor sigma (1 cm) over the information.
  EXPECT_LT(std::sqrt(m.covariance(0, 0)), 0.01);
}

// ---- 4. loop closure with the Mapper ---------------------------------------------

// A rectangular corridor loop: outer walls 13 x 11 m, an inner block, the
// robot on the 10 x 8 m centre line. Pillars and boxes along the walls give
// the corridors features (placed irregularly, so places differ).
World loopWorld() {
  World w;
  w.box(-1.5, -1.5, 11.5, 9.5);
  w.box(1.5, 1.5, 8.5, 6.5);
  w.box(3.0, -1.5, 3.4, -1.1);
  w.box(6.1, 1.2, 6.9, 1.5);
  w.pillar(8.0, -1.0, 0.2);
  w.box(11.1, 2.5, 11.5, 3.3);
  w.pillar(9.0, 4.6, 0.25);
  w.box(8.5, 7.0, 8.9, 7.3);
  w.pillar(5.5, 9.0, 0.2);
  w.box(2.2, 9.1, 3.4, 9.5);
  w.box(-1.5, 5.0, -1.0, 5.6);
  w.pillar(1.0, 2.5, 0.2);
  w.pillar(-1.0, 1.0, 0.15);
  return w;
}

struct Step {
  double t;
  Pose2 truth;     ///< T_world_base
  Pose2 odometry;  ///< drifting T_odom_base
};

// Around the loop counter-clockwise, 0.2 m per step, turning 90 deg in place
// (6 x 15 deg) at each corner, then 4 m along the first side again. The
// odometry has a 3 % scale error on distance, 2 % on turns and a heading drift
// of 1 deg per metre.
std::vector<Step> loopDrive() {
  std::vector<Step> steps;
  Pose2 truth, odom;
  double t = 0.0;
  steps.push_back({t, truth, odom});
  const auto advance = [&](double forward, double turn) {
    truth = truth * Pose2(forward, 0.0, turn);
    odom = odom * Pose2(1.03 * forward, 0.0, 1.02 * turn + 1.0 * kDeg * forward);
    t += 0.1;
    steps.push_back({t, truth, odom});
  };
  for (double side : {10.0, 8.0, 10.0, 8.0, 4.0}) {
    const int n = static_cast<int>(std::lround(side / 0.2));
    for (int k = 0; k < n; ++k) advance(0.2, 0.0);
    if (side == 4.0) break;
    for (int k = 0; k < 6; ++k) advance(0.0, 15.0 * kDeg);
  }
  return steps;
}

core::Pose3 toPose3(const Pose2& p) {
  return core::Pose3(Eigen::Matrix3d(Eigen::AngleAxisd(p.theta(), Eigen::Vector3d::UnitZ())),
                     Eigen::Vector3d(p.x(), p.y(), 0.0));
}

struct LoopRun {
  double ate = 0.0;        ///< RMS position error of the keyframe poses, m
  double end_error = 0.0;  ///< position error of the last keyframe, m
  std::size_t poses = 0;
  ScanMatcher2dStats stats;
};

// `blind(i)`: the scan of step i has no return (every beam at max range) and no
// odometry pose, as a blocked laser whose odometry reading was stale.
LoopRun runLoop(bool loop_closure, bool loop_thread,
                const std::function<void(core::ParameterMap&)>& more = {},
                std::shared_ptr<const core::MapSnapshot>* snapshot = nullptr,
                const std::function<bool(std::size_t)>& blind = {}) {
  const World world = loopWorld();
  const std::vector<Step> steps = loopDrive();
  std::unique_ptr<core::Mapper> mapper = testing::makeCeresMapper(2);

  OdometryOptions oo;
  oo.sensors = {"odometry"};
  auto odom_made = OdometryPlugin::create("odometry", oo);
  EXPECT_TRUE(odom_made.ok()) << odom_made.error();
  std::shared_ptr<OdometryPlugin> odom = std::move(odom_made).value();
  EXPECT_TRUE(odom->start(*mapper).ok());
  mapper->addPoseSource(odom);

  core::ParameterMap p("plugins.scan_matcher.params");
  p.set("sensors", "laser");
  p.set("loop_closure", loop_closure);
  p.set("loop_thread", loop_thread);
  if (more) more(p);
  auto options = ScanMatcher2dPlugin::optionsFrom(p);
  EXPECT_TRUE(options.ok()) << options.error();
  auto plugin_made = ScanMatcher2dPlugin::create("scan_matcher", *options);
  EXPECT_TRUE(plugin_made.ok()) << plugin_made.error();
  std::unique_ptr<ScanMatcher2dPlugin> plugin = std::move(plugin_made).value();
  EXPECT_TRUE(plugin->start(*mapper).ok());

  std::mt19937 rng(2024);
  const Laser laser = Laser::fullCircle(15.0);
  core::ElementId id = 0;
  for (const Step& s : steps) {
    const Timestamp stamp = Timestamp::fromSeconds(s.t);
    EXPECT_TRUE(odom->addPose(stamp, toPose3(s.odometry)).ok());
    auto scan = simulate(world, s.truth, laser, rng);
    scan->odometry_pose = s.odometry;
    if (blind && blind(static_cast<std::size_t>(id))) {
      std::fill(scan->ranges.begin(), scan->ranges.end(), scan->max_range);
      scan->odometry_pose.reset();
    }
    core::Element e;
    e.id = ++id;
    e.stamp = stamp;
    e.sensor = "laser";
    e.raw = scan;
    const core::Status st = plugin->process(e);
    EXPECT_TRUE(st.ok()) << st.message();
    const auto c = mapper->commit();
    EXPECT_TRUE(c.ok()) << c.error();
  }
  plugin->flush();
  const auto f = mapper->finish();
  EXPECT_TRUE(f.ok()) << f.error();
  plugin->stop();
  if (snapshot != nullptr) *snapshot = mapper->latestSnapshot();

  LoopRun run;
  run.stats = plugin->stats();
  double sse = 0.0;
  for (const Step& s : steps) {
    const auto key = mapper->findSymbolAtTime(Timestamp::fromSeconds(s.t));
    if (!key) continue;
    const auto v = mapper->estimate(*key);
    if (!v) continue;
    const double e = (v->pose2().translation() - s.truth.translation()).norm();
    sse += e * e;
    run.end_error = e;
    ++run.poses;
  }
  run.ate = run.poses > 0 ? std::sqrt(sse / static_cast<double>(run.poses)) : 1e9;
  return run;
}

TEST(ScanMatcher2dPluginTest, DriveIsADriftingLoop) {
  const std::vector<Step> steps = loopDrive();
  // The truth closes the loop onto the first side; the odometry does not.
  EXPECT_NEAR(steps.back().truth.x(), 4.0, 1e-9);
  EXPECT_NEAR(steps.back().truth.y(), 0.0, 1e-9);
  EXPECT_GT((steps.back().odometry.translation() - steps.back().truth.translation()).norm(), 0.5);
}

TEST(ScanMatcher2dPluginTest, LoopClosureCorrectsTheDrift) {
  const LoopRun without = runLoop(false, false);
  const LoopRun inline_loops = runLoop(true, false);
  const LoopRun threaded = runLoop(true, true);
  for (const LoopRun* r : {&without, &inline_loops, &threaded}) {
    std::printf(
        "ate %.3f m, end %.3f m, %zu poses; scans %zu, keyframes %zu, failures %zu, "
        "degenerate %zu, loops %zu/%zu/%zu (candidates/accepted/rejected), %.2f + %.2f s\n",
        r->ate, r->end_error, r->poses, r->stats.scans, r->stats.keyframes, r->stats.match_failures,
        r->stats.degenerate, r->stats.loop_candidates, r->stats.loops_accepted,
        r->stats.loops_rejected, r->stats.tracking_time_s, r->stats.loop_time_s);
  }
  EXPECT_GT(without.poses, 50u);
  EXPECT_EQ(without.stats.loops_accepted, 0u);
  EXPECT_GT(without.ate, 0.3);
  for (const LoopRun* r : {&inline_loops, &threaded}) {
    SCOPED_TRACE(r == &threaded ? "loop_thread: true" : "loop_thread: false");
    EXPECT_GT(r->stats.loops_accepted, 0u);
    EXPECT_LT(r->ate, 0.1);
    EXPECT_LT(r->ate, 0.5 * without.ate);
  }
}

// Issue 13: a revisit whose drift is beyond the loop window is missed by the
// normal search and closed by the wide one (two consistent matches).
TEST(ScanMatcher2dPluginTest, WideSearchClosesALoopBeyondTheWindow) {
  const auto narrow = [](core::ParameterMap& p) {
    // Candidates only within 0.3 m by the estimate, far below the drift at the revisit.
    p.set("loop_search_radius", 0.3);
    p.set("loop_linear_window", 0.2);
    p.set("loop_local_linear_window", 0.1);
  };
  const LoopRun missed = runLoop(true, false, narrow);
  const LoopRun wide = runLoop(true, false, [&](core::ParameterMap& p) {
    narrow(p);
    p.set("loop_wide_linear_window", 3.0);
    p.set("loop_wide_every", 1);
  });
  std::printf("narrow window: ate %.3f m, %zu loops; wide: ate %.3f m, %zu loops (%zu wide of %zu "
              "searches, %zu unconfirmed)\n",
              missed.ate, missed.stats.loops_accepted, wide.ate, wide.stats.loops_accepted,
              wide.stats.loops_wide, wide.stats.wide_searches, wide.stats.loops_wide_unconfirmed);
  // Deterministic (loop_thread false): the narrow search closes the loop only
  // late, once the drift has come within 0.3 m (0.091 m ATE); the wide one
  // closes it at the revisit (0.040 m).
  EXPECT_EQ(missed.stats.loops_wide, 0u);
  EXPECT_EQ(missed.stats.wide_searches, 0u);
  EXPECT_GT(missed.ate, 0.07);
  EXPECT_GE(wide.stats.loops_wide, 2u);  // a confirmed pair
  EXPECT_LT(wide.ate, 0.06);
  EXPECT_LT(wide.ate, 0.6 * missed.ate);
}

// Issue 13: loop_min_sigma_xy / loop_min_sigma_theta_deg loosen the loop
// factors only (in quadrature, on top of min_sigma_*): the laser factors of
// the tracking chain keep their ICP covariance.
TEST(ScanMatcher2dPluginTest, LoopMinSigmaLoosensOnlyTheLoopFactors) {
  const double floor_xy = 0.01, floor_theta = 0.2 * kDeg;  // the defaults of min_sigma_*
  const double loop_xy = 0.05, loop_theta = 1.0 * kDeg;
  std::shared_ptr<const core::MapSnapshot> plain, loosened;
  const LoopRun a = runLoop(true, false, {}, &plain);
  const LoopRun b = runLoop(
      true, false,
      [&](core::ParameterMap& p) {
        p.set("loop_min_sigma_xy", loop_xy);
        p.set("loop_min_sigma_theta_deg", 1.0);
      },
      &loosened);
  ASSERT_TRUE(plain && loosened);
  EXPECT_GT(a.stats.loops_accepted, 0u);
  EXPECT_GT(b.stats.loops_accepted, 0u);
  // The loosened loops still correct the drift of the loop drive.
  EXPECT_LT(b.ate, 0.1);
  const auto check = [&](const core::MapSnapshot& snap, bool loose) {
    std::size_t loops = 0, chain = 0;
    for (const auto& [id, edge] : snap.graph->edges()) {
      if (edge.plugin != "scan_matcher") continue;
      ASSERT_EQ(edge.covariance.rows(), 3);
      // Isotropic additions: the x-y trace grows by 2 s^2 whatever the rotation.
      const double xy = edge.covariance(0, 0) + edge.covariance(1, 1);
      const double th = edge.covariance(2, 2);
      EXPECT_GE(xy, 2.0 * floor_xy * floor_xy * (1.0 - 1e-9));
      EXPECT_GE(th, floor_theta * floor_theta * (1.0 - 1e-9));
      if (edge.loop_closure) {
        ++loops;
        if (loose) {
          EXPECT_GE(xy, 2.0 * (floor_xy * floor_xy + loop_xy * loop_xy) * (1.0 - 1e-9));
          EXPECT_GE(th, (floor_theta * floor_theta + loop_theta * loop_theta) * (1.0 - 1e-9));
        } else {
          EXPECT_LT(xy, 2.0 * loop_xy * loop_xy);  // the ICP covariance of a loop is mm
          EXPECT_LT(th, loop_theta * loop_theta);
        }
      } else {
        ++chain;
        EXPECT_LT(th, loop_theta * loop_theta);  // tracking factors are untouched
      }
    }
    EXPECT_GT(loops, 0u);
    EXPECT_GT(chain, 50u);
  };
  check(*plain, false);
  check(*loosened, true);
}

// Issue 13: every scan between keyframes is in a PoseTrack2, and the dense
// trajectory (trajectory output, every_measurement) has a pose at every scan.
TEST(ScanMatcher2dPluginTest, EveryScanHasATrackedPoseInTheDenseTrajectory) {
  std::shared_ptr<const core::MapSnapshot> snapshot;
  const LoopRun run = runLoop(true, false, {}, &snapshot);
  ASSERT_TRUE(snapshot);
  std::size_t entries = 0, tracks = 0, closed = 0;
  for (const core::AttachedData& a : *snapshot->attached) {
    const auto track = std::dynamic_pointer_cast<const core::PoseTrack2>(a.data);
    if (!track) continue;
    ++tracks;
    entries += track->entries.size();
    closed += track->next ? 1 : 0;
    EXPECT_EQ(a.sensor, "laser/track");
  }
  EXPECT_EQ(entries + run.stats.keyframes, run.stats.scans);
  EXPECT_EQ(closed + 1, run.stats.keyframes);  // every keyframe but the last closes a track
  EXPECT_GE(tracks, closed);
  const core::Trajectory sparse = TrajectoryOutput::trajectoryOf(*snapshot);
  const core::Trajectory dense = TrajectoryOutput::denseTrajectoryOf(*snapshot);
  EXPECT_EQ(sparse.size(), run.stats.keyframes);
  EXPECT_EQ(dense.size(), run.stats.scans);
  // The dense poses follow the truth about as well as the keyframes do.
  const std::vector<Step> steps = loopDrive();
  double sse = 0.0;
  std::size_t n = 0;
  for (const Step& s : steps) {
    const auto i = dense.nearest(Timestamp::fromSeconds(s.t), 1000);
    if (!i) continue;
    const Eigen::Vector3d p = dense.pose(*i).translation();
    sse += (p.head<2>() - s.truth.translation()).squaredNorm();
    ++n;
  }
  EXPECT_EQ(n, steps.size());
  EXPECT_LT(std::sqrt(sse / static_cast<double>(n)), 0.1);
  // Keyframe stamps keep the keyframe estimate exactly.
  for (const core::StampedPose3& kf : sparse) {
    const auto i = dense.nearest(kf.stamp, 0);
    ASSERT_TRUE(i);
    EXPECT_LT((dense.pose(*i).translation() - kf.pose.translation()).norm(), 1e-12);
  }
}

// Scans without odometry (the carmen reader leaves out stale readings) that
// cannot be matched either are guessed from the previous motion; the next
// reading's step then counts from the scan of the last reading, so what the
// odometry saw in the gap is not lost. Here the laser is blind for the last
// 2 scans of each straight side and the first 4 of each 90 deg turn: the
// previous motion (0.2 m ahead) misses 60 deg of every turn, and only the
// odometry from the last reading brings the heading back.
TEST(ScanMatcher2dPluginTest, AfterScansWithoutOdometryTheStepCountsFromTheLastReading) {
  const std::vector<Step> steps = loopDrive();
  std::vector<bool> gap(steps.size(), false);  // by step (the index runLoop passes)
  for (std::size_t i = 1; i < steps.size(); ++i) {
    const bool turning = steps[i].truth.theta() != steps[i - 1].truth.theta();
    const bool turn_starts = turning && steps[i - 1].truth.theta() == steps[i - 2].truth.theta();
    if (!turn_starts) continue;
    for (std::size_t k = i - 2; k < i + 4 && k < steps.size(); ++k) gap[k] = true;
  }
  const auto blind = [&](std::size_t step) { return gap[step]; };
  const LoopRun run = runLoop(false, false, {}, nullptr, blind);
  const LoopRun clear = runLoop(false, false);
  std::printf("blind in the turns: ate %.3f m (%zu scans without odometry, %zu failures); "
              "clear: ate %.3f m\n",
              run.ate, run.stats.scans_without_odometry, run.stats.match_failures, clear.ate);
  EXPECT_EQ(run.stats.scans_without_odometry, 24u);  // 4 turns x 6 scans
  EXPECT_GE(run.stats.match_failures, 24u);
  // Odometry-grade (no loop closure): the 4 turns are kept; losing 60 deg of
  // each would leave metres of error.
  EXPECT_LT(run.ate, clear.ate + 0.1);
}

// ---- 5. parameters ------------------------------------------------------------

core::ParameterMap baseParams() {
  core::ParameterMap p("plugins.sm.params");
  p.set("sensors", "laser", 2);
  return p;
}

TEST(ScanMatcher2dPluginTest, OptionsFromDefaultsAndValues) {
  core::ParameterMap p = baseParams();
  p.set("keyframe_angle_deg", 5.0, 3);
  p.set("loop_kernel", "huber:0.5", 4);
  p.set("submap_keyframes", 3, 5);
  p.set("loop_thread", false, 6);
  auto o = ScanMatcher2dPlugin::optionsFrom(p);
  ASSERT_TRUE(o.ok()) << o.error();
  EXPECT_EQ(o->sensors, std::vector<std::string>{"laser"});
  EXPECT_NEAR(o->keyframe_angle, 5.0 * kDeg, 1e-12);
  EXPECT_EQ(o->submap_keyframes, 3);
  EXPECT_FALSE(o->loop_thread);
  EXPECT_TRUE(o->loop_closure);
  EXPECT_NEAR(o->icp.trim_fraction, 0.9, 1e-12);
}

TEST(ScanMatcher2dPluginTest, OptionsFromRejectsUnknownKeysAndBadKernels) {
  core::ParameterMap typo = baseParams();
  typo.set("keyframe_distanse", 0.5, 7);
  EXPECT_THAT(ScanMatcher2dPlugin::optionsFrom(typo).error(),
              HasSubstr("plugins.sm.params.keyframe_distanse (line 7): unknown parameter"));

  core::ParameterMap kernel = baseParams();
  kernel.set("loop_kernel", "cauchyy:1", 8);
  EXPECT_THAT(ScanMatcher2dPlugin::optionsFrom(kernel).error(),
              HasSubstr("plugins.sm.params.loop_kernel (line 8)"));

  core::ParameterMap none("plugins.sm.params");
  EXPECT_THAT(ScanMatcher2dPlugin::optionsFrom(none).error(), HasSubstr("sensors"));

  core::ParameterMap negative = baseParams();
  negative.set("submap_keyframes", -2, 9);
  EXPECT_THAT(ScanMatcher2dPlugin::optionsFrom(negative).error(),
              HasSubstr("plugins.sm.params.submap_keyframes (line 9): -2 is out of range"));

  core::ParameterMap wrong_type = baseParams();
  wrong_type.set("voxel", "fine", 10);
  EXPECT_THAT(ScanMatcher2dPlugin::optionsFrom(wrong_type).error(), HasSubstr("voxel (line 10)"));
}

// Every out-of-range value is rejected, and the message names the parameter
// (the YAML key the user wrote).
TEST(ScanMatcher2dPluginTest, OptionsFromRejectsBadRangesNamingTheKey) {
  struct Bad {
    const char* key;
    double value;
  };
  const Bad bad[] = {
      {"min_range", -1.0},
      {"max_range", 0.05},  // below min_range
      {"voxel", -0.1},
      {"normal_radius", 0.0},
      {"keyframe_distance", -1.0},
      {"keyframe_angle_deg", -5.0},
      {"search_linear_window", -0.1},
      {"search_resolution", 0.0},
      {"search_sigma", 0.0},
      {"icp_trim_fraction", 1.5},
      {"icp_trim_fraction", 0.0},
      {"icp_min_correspondence_distance", 0.0},
      {"icp_max_correspondence_distance", 0.8},  // more than 2 x normal_radius
      {"covariance_scale", 0.0},
      {"min_sigma_xy", 0.0},
      {"min_sigma_theta_deg", -1.0},
      {"loop_search_radius", 0.0},
      {"loop_min_path_gap", -1.0},
      {"loop_min_score", 1.5},
      {"loop_min_inlier_fraction", -0.1},
      {"loop_max_sigma_xy", 0.0},
      {"loop_min_sigma_xy", -0.1},
      {"loop_min_sigma_theta_deg", -1.0},
      {"loop_resolution", 0.0},
  };
  for (const Bad& b : bad) {
    core::ParameterMap p = baseParams();
    p.set(b.key, b.value, 12);
    auto o = ScanMatcher2dPlugin::optionsFrom(p);
    ASSERT_FALSE(o.ok()) << b.key << " = " << b.value << " was accepted";
    EXPECT_THAT(o.error(), HasSubstr(b.key)) << b.key << " = " << b.value;
  }
  core::ParameterMap zero_iterations = baseParams();
  zero_iterations.set("icp_max_iterations", 0, 13);
  auto o = ScanMatcher2dPlugin::optionsFrom(zero_iterations);
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error(), HasSubstr("icp_max_iterations"));
  core::ParameterMap zero_candidates = baseParams();
  zero_candidates.set("loop_max_candidates", 0, 14);
  o = ScanMatcher2dPlugin::optionsFrom(zero_candidates);
  ASSERT_FALSE(o.ok());
  EXPECT_THAT(o.error(), HasSubstr("loop_max_candidates"));
}

// ---- 6. robustness --------------------------------------------------------------

std::unique_ptr<core::Mapper> mapper2d() {
  core::MapperOptions mo;
  mo.dimension = 2;
  return testing::makeCeresMapper(mo);
}

std::unique_ptr<ScanMatcher2dPlugin> plugin(bool loop_closure = false) {
  core::ParameterMap p = baseParams();
  p.set("loop_closure", loop_closure);
  auto o = ScanMatcher2dPlugin::optionsFrom(p);
  EXPECT_TRUE(o.ok()) << o.error();
  auto made = ScanMatcher2dPlugin::create("sm", *o);
  EXPECT_TRUE(made.ok()) << made.error();
  return std::move(made).value();
}

TEST(ScanMatcher2dPluginTest, APayloadThatIsNotALaserScanIsAnErrorNamingTheElement) {
  auto sm = plugin();
  core::Element e;
  e.id = 5;
  e.stamp = Timestamp::fromSeconds(1.0);
  e.sensor = "laser";
  e.location.path = "scans.log";
  e.location.line = 12;
  e.raw = std::make_shared<core::PointCloud>();
  EXPECT_THAT(sm->process(e).message(), HasSubstr("before start"));
  auto mapper = mapper2d();
  ASSERT_TRUE(sm->start(*mapper).ok());
  const core::Status s = sm->process(e);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("element scans.log:12 of sensor 'laser'"));
  EXPECT_THAT(s.message(), HasSubstr("not a laser scan"));
  e.raw.reset();  // not loaded
  EXPECT_THAT(sm->process(e).message(), HasSubstr("not a laser scan"));

  core::MapperOptions three;
  three.dimension = 3;
  auto mapper3 = testing::makeCeresMapper(three);
  ASSERT_TRUE(mapper3);
  EXPECT_THAT(plugin()->start(*mapper3).message(), HasSubstr("needs a 2D map"));
}

TEST(ScanMatcher2dPluginTest, NanRangesAreIgnored) {
  std::mt19937 rng(21);
  const World w = room();
  Laser clean;
  clean.outliers = 0.0;
  auto scan = simulate(w, Pose2(4.5, 4.0, 0.3), clean, rng);
  const std::size_t valid = scan->numValid();
  auto with_nan = std::make_shared<core::LaserScan>(*scan);
  for (std::size_t i = 0; i < with_nan->ranges.size(); i += 3) {
    with_nan->ranges[i] = std::numeric_limits<float>::quiet_NaN();
  }
  const s2::Points pts = s2::scanToPoints(*with_nan, 0.1, 30.0);
  EXPECT_LT(pts.size(), valid);
  EXPECT_GT(pts.size(), valid / 2);
  for (const Eigen::Vector2d& p : pts) EXPECT_TRUE(p.allFinite());

  // Through the plugin: scans with NaNs (and one all-NaN scan) track like the
  // rest; poses stay finite.
  auto mapper = mapper2d();
  auto sm = plugin();
  ASSERT_TRUE(sm->start(*mapper).ok());
  for (int k = 0; k < 8; ++k) {
    auto s =
        std::make_shared<core::LaserScan>(*simulate(w, Pose2(4.5 + 0.1 * k, 4.0, 0.3), clean, rng));
    for (std::size_t i = k % 3; i < s->ranges.size(); i += 3) {
      s->ranges[i] = std::numeric_limits<float>::quiet_NaN();
    }
    if (k == 4)
      std::fill(s->ranges.begin(), s->ranges.end(), std::numeric_limits<float>::quiet_NaN());
    core::Element e;
    e.id = static_cast<core::ElementId>(k + 1);
    e.stamp = Timestamp::fromSeconds(k);
    e.sensor = "laser";
    e.raw = s;
    const core::Status st = sm->process(e);
    EXPECT_TRUE(st.ok()) << st.message();
  }
  ASSERT_TRUE(mapper->finish().ok());
  const ScanMatcher2dStats stats = sm->stats();
  EXPECT_EQ(stats.scans, 8u);
  EXPECT_GE(stats.keyframes, 2u);       // 0.7 m travelled, keyframes every 0.3 m
  EXPECT_LE(stats.match_failures, 1u);  // at most the all-NaN scan
  for (int k = 0; k < 8; ++k) {
    const auto key = mapper->findSymbolAtTime(Timestamp::fromSeconds(k));
    if (!key) continue;
    const Pose2 est = mapper->estimate(*key)->pose2();
    EXPECT_TRUE(est.translation().allFinite() && std::isfinite(est.theta()));
    // The first pose is the anchor at the origin: estimates are relative to scan 0.
    EXPECT_NEAR(est.x(), 0.1 * k * std::cos(0.3), 0.02) << k;
    EXPECT_NEAR(est.y(), -0.1 * k * std::sin(0.3), 0.02) << k;
  }
}

// Down a featureless corridor the tracking matches are degenerate: the plugin
// must still add its factors (the inflated covariance is a valid noise model)
// and leave the along-axis motion to the odometry, while holding the lateral
// position and the heading.
TEST(ScanMatcher2dPluginTest, ACorridorLeavesTheAxisToTheOdometry) {
  World corridor;
  corridor.wall(-200.0, -1.0, 200.0, -1.0);
  corridor.wall(-200.0, 1.0, 200.0, 1.0);
  core::MapperOptions mo;
  mo.dimension = 2;
  auto mapper = testing::makeCeresMapper(mo);
  ASSERT_TRUE(mapper);
  OdometryOptions oo;
  oo.sensors = {"odometry"};
  std::shared_ptr<OdometryPlugin> odom = std::move(OdometryPlugin::create("odometry", oo)).value();
  ASSERT_TRUE(odom->start(*mapper).ok());
  mapper->addPoseSource(odom);
  auto sm = plugin();
  ASSERT_TRUE(sm->start(*mapper).ok());
  std::mt19937 rng(41);
  const Laser laser = Laser::fullCircle(15.0);
  for (int k = 0; k <= 30; ++k) {  // 6 m at 0.2 m; the odometry reads 5 % long
    const Pose2 truth(0.2 * k, 0.0, 0.0), odometry(1.05 * 0.2 * k, 0.0, 0.0);
    const Timestamp stamp = Timestamp::fromSeconds(0.1 * k);
    ASSERT_TRUE(odom->addPose(stamp, toPose3(odometry)).ok());
    auto scan = simulate(corridor, truth, laser, rng);
    scan->odometry_pose = odometry;
    core::Element e;
    e.id = static_cast<core::ElementId>(k + 1);
    e.stamp = stamp;
    e.sensor = "laser";
    e.raw = scan;
    const core::Status st = sm->process(e);
    ASSERT_TRUE(st.ok()) << st.message();
    ASSERT_TRUE(mapper->commit().ok());
  }
  ASSERT_TRUE(mapper->finish().ok());
  // 6 m at keyframe_distance 0.3 m: about 20 keyframes, each matched
  // (degenerately) to the previous one, and the last one near the end.
  const ScanMatcher2dStats stats = sm->stats();
  EXPECT_GE(stats.keyframes, 15u) << "the tracker stopped advancing along the corridor";
  EXPECT_GT(stats.degenerate, stats.keyframes / 2);
  EXPECT_EQ(mapper->graph().edgesOfPlugin("sm").size(), stats.keyframes - 1);
  int last = -1;
  for (int k = 0; k <= 30; ++k) {
    const auto key = mapper->findSymbolAtTime(Timestamp::fromSeconds(0.1 * k));
    if (!key) continue;
    last = k;
    const Pose2 est = mapper->estimate(*key)->pose2();
    EXPECT_NEAR(est.x(), 1.05 * 0.2 * k, 0.1) << k;  // the odometry's; the laser cannot see it
    EXPECT_NEAR(est.y(), 0.0, 0.02) << k;
    EXPECT_LT(std::abs(est.theta()), 0.5 * kDeg) << k;
  }
  EXPECT_GE(last, 27) << "last keyframe at scan " << last << " of 30";
}

}  // namespace
}  // namespace omnimapper::plugins
