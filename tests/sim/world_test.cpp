// Ray casting is exact: rays against walls, boxes (axis-aligned and rotated),
// cylinders and planes hit where the geometry says, to 1e-9 m.
#include "omnimapper/sim/world.h"

#include <gtest/gtest.h>

#include <cmath>

#include "omnimapper/sim/scenario.h"
#include "surface_distance.h"

namespace omnimapper::sim {
namespace {

constexpr double kTol = 1e-9;

World singleWall() {
  World w("wall");
  w.addMaterial(Material{});
  Wall wall;
  wall.a = Eigen::Vector2d(5.0, -2.0);
  wall.b = Eigen::Vector2d(5.0, 2.0);
  wall.z0 = 0.0;
  wall.z1 = 2.0;
  w.addWall(wall);
  return w;
}

TEST(SimWorld, RayHitsWallAtGeometricDistance) {
  const World w = singleWall();
  // A ray from the origin at angle a hits x = 5 at range 5 / cos(a).
  for (double a : {0.0, 0.1, -0.3, 0.38}) {
    const Eigen::Vector3d d(std::cos(a), std::sin(a), 0.0);
    const auto hit = w.raycast(Eigen::Vector3d(0, 0, 1.0), d, 30.0);
    ASSERT_TRUE(hit) << a;
    EXPECT_NEAR(hit->range, 5.0 / std::cos(a), kTol);
    EXPECT_NEAR(hit->point.x(), 5.0, kTol);
    EXPECT_NEAR(hit->normal.x(), -1.0, kTol);  // facing the ray origin
  }
  // Past the end of the segment (y = 5 tan(0.5) = 2.73 > 2): no hit; above the top: no hit.
  EXPECT_FALSE(w.raycast(Eigen::Vector3d(0, 0, 1.0),
                         Eigen::Vector3d(std::cos(0.5), std::sin(0.5), 0), 30.0));
  EXPECT_FALSE(w.raycast(Eigen::Vector3d(0, 0, 2.5), Eigen::Vector3d(1, 0, 0), 30.0));
  // Beyond max range: no hit.
  EXPECT_FALSE(w.raycast(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(1, 0, 0), 4.99));
}

TEST(SimWorld, RayHitsRotatedBoxFace) {
  Box b;
  b.center = Eigen::Vector3d(10.0, 3.0, 1.0);
  b.half_extents = Eigen::Vector3d(1.0, 2.0, 1.0);
  b.yaw = M_PI / 6;
  // A ray along the box's own -x axis towards its centre enters through the
  // +x face at distance (start distance - 1).
  const Eigen::Vector3d ax(std::cos(b.yaw), std::sin(b.yaw), 0.0);
  const Eigen::Vector3d origin = b.center + 7.0 * ax;
  Eigen::Vector3d n;
  const auto t = intersectBox(b, origin, -ax, 0.0, 100.0, &n);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 6.0, kTol);
  EXPECT_NEAR((n - ax).norm(), 0.0, kTol);
  // Oblique ray onto the +y face of an axis-aligned box.
  Box a;
  a.center = Eigen::Vector3d(0, 0, 0);
  a.half_extents = Eigen::Vector3d(1, 1, 1);
  const Eigen::Vector3d o(0.3, 5.0, 0.2);
  const Eigen::Vector3d target(0.5, 1.0, -0.4);
  const Eigen::Vector3d d = (target - o).normalized();
  const auto ta = intersectBox(a, o, d, 0.0, 100.0, &n);
  ASSERT_TRUE(ta);
  EXPECT_NEAR(*ta, (target - o).norm(), kTol);
  EXPECT_NEAR(n.y(), 1.0, kTol);
  // From inside: the exit face.
  const auto ti =
      intersectBox(a, Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 0, 1), 0.0, 100.0, &n);
  ASSERT_TRUE(ti);
  EXPECT_NEAR(*ti, 1.0, kTol);
}

TEST(SimWorld, RayHitsCylinderSideAndCap) {
  Cylinder c;
  c.center = Eigen::Vector2d(4.0, 1.0);
  c.radius = 0.5;
  c.z0 = 0.0;
  c.z1 = 3.0;
  Eigen::Vector3d n;
  // Through the axis: hits at distance 4 - 0.5.
  const Eigen::Vector3d o(0.0, 1.0, 1.0);
  auto t = intersectCylinder(c, o, Eigen::Vector3d(1, 0, 0), 0.0, 100.0, &n);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 3.5, kTol);
  EXPECT_NEAR(n.x(), -1.0, kTol);
  // Off-axis by h: the chord gives t = 4 - sqrt(r^2 - h^2).
  const double h = 0.3;
  t = intersectCylinder(c, Eigen::Vector3d(0.0, 1.0 + h, 1.0), Eigen::Vector3d(1, 0, 0), 0.0, 100.0,
                        &n);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 4.0 - std::sqrt(0.25 - h * h), kTol);
  // Straight down onto the top cap.
  t = intersectCylinder(c, Eigen::Vector3d(4.1, 1.2, 10.0), Eigen::Vector3d(0, 0, -1), 0.0, 100.0,
                        &n);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 7.0, kTol);
  EXPECT_NEAR(n.z(), 1.0, kTol);
  // Miss: passes beside.
  EXPECT_FALSE(intersectCylinder(c, Eigen::Vector3d(0.0, 1.6, 1.0), Eigen::Vector3d(1, 0, 0), 0.0,
                                 100.0, &n));
}

TEST(SimWorld, RayHitsSlopedPlane) {
  Plane p;
  p.normal = Eigen::Vector3d(-0.01, -0.005, 1.0).normalized();
  p.offset = 0.0;
  Eigen::Vector3d n;
  // Straight down from 10 m above (x, y): the ground is at z = 0.01 x + 0.005 y.
  const double x = 40.0, y = -20.0;
  const auto t =
      intersectPlane(p, Eigen::Vector3d(x, y, 10.0), Eigen::Vector3d(0, 0, -1), 0.0, 100.0, &n);
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 10.0 - (0.01 * x + 0.005 * y), kTol);
}

TEST(SimWorld, WorldRaycastTakesNearestPrimitive) {
  World w = singleWall();
  Cylinder c;
  c.center = Eigen::Vector2d(3.0, 0.0);
  c.radius = 0.25;
  w.addCylinder(c);
  const auto hit = w.raycast(Eigen::Vector3d(0, 0, 1.0), Eigen::Vector3d(1, 0, 0), 30.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->range, 2.75, kTol);
}

TEST(SimWorld, BuiltInWorldsHitTheirOwnSurfaces) {
  for (const std::string& name : scenarioNames()) {
    auto sc = makeScenario(name);
    ASSERT_TRUE(sc.ok()) << sc.error();
    const World& w = sc->world;
    const Eigen::Vector2d start = sc->waypoints.front();
    int hits = 0;
    for (int i = 0; i < 200; ++i) {
      const double az = 2 * M_PI * i / 200.0, el = -0.4 + 0.8 * (i % 7) / 6.0;
      const Eigen::Vector3d d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                              std::sin(el));
      const auto hit = w.raycast(Eigen::Vector3d(start.x(), start.y(), 1.2), d, 200.0);
      if (!hit) {
        continue;
      }
      ++hits;
      EXPECT_LT(testing::surfaceDistance(w, hit->point), 1e-9) << name;
    }
    EXPECT_GT(hits, 100) << name;
  }
  EXPECT_FALSE(makeScenario("moon").ok());
}

}  // namespace
}  // namespace omnimapper::sim
