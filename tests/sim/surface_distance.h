// Test helper: the distance from a point to the nearest surface of a World,
// computed from the primitives' distance functions (independent of the ray
// casting it checks).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "omnimapper/sim/world.h"

namespace omnimapper::sim::testing {

inline double surfaceDistance(const World& w, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const Plane& pl : w.planes()) {
    best = std::min(best, std::abs(pl.normal.dot(p) - pl.offset));
  }
  for (const Wall& wl : w.walls()) {
    const Eigen::Vector2d ab = wl.b - wl.a;
    const double s =
        std::clamp((Eigen::Vector2d(p.x(), p.y()) - wl.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Eigen::Vector2d q = wl.a + s * ab;
    const Eigen::Vector3d c(q.x(), q.y(), std::clamp(p.z(), wl.z0, wl.z1));
    best = std::min(best, (p - c).norm());
  }
  for (const Box& b : w.boxes()) {
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    const Eigen::Vector3d r = p - b.center;
    const Eigen::Vector3d pb(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
    const Eigen::Vector3d q = pb.cwiseAbs() - b.half_extents;
    const double sdf = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    best = std::min(best, std::abs(sdf));
  }
  for (const Cylinder& cy : w.cylinders()) {
    const double dr = std::hypot(p.x() - cy.center.x(), p.y() - cy.center.y()) - cy.radius;
    const double dz = std::abs(p.z() - 0.5 * (cy.z0 + cy.z1)) - 0.5 * (cy.z1 - cy.z0);
    const double sdf =
        std::min(std::max(dr, dz), 0.0) + std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    best = std::min(best, std::abs(sdf));
  }
  return best;
}

}  // namespace omnimapper::sim::testing
