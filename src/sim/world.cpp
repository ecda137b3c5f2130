// Closed-form ray-primitive intersections. Each primitive returns the ray
// parameter t of its nearest intersection in (t_min, t_max]; the world takes
// the minimum over all primitives. With unit directions t is the range in
// metres. No acceleration structure: the built-in worlds have at most a few
// hundred primitives, and a cheap bound rejects most of them per ray.
#include "omnimapper/sim/world.h"

#include <cmath>
#include <limits>

namespace omnimapper::sim {

namespace {

constexpr double kParallelEps = 1e-12;

}  // namespace

int World::addMaterial(const Material& m) {
  materials_.push_back(m);
  return static_cast<int>(materials_.size()) - 1;
}

std::optional<double> intersectPlane(const Plane& p, const Eigen::Vector3d& o,
                                     const Eigen::Vector3d& d, double t_min, double t_max,
                                     Eigen::Vector3d* normal) {
  // n . (o + t d) = offset  =>  t = (offset - n . o) / (n . d).
  const double nd = p.normal.dot(d);
  if (std::abs(nd) < kParallelEps) {
    return std::nullopt;
  }
  const double t = (p.offset - p.normal.dot(o)) / nd;
  if (!(t > t_min && t <= t_max)) {
    return std::nullopt;
  }
  if (normal) {
    *normal = p.normal;
  }
  return t;
}

std::optional<double> intersectWall(const Wall& w, const Eigen::Vector3d& o,
                                    const Eigen::Vector3d& d, double t_min, double t_max,
                                    Eigen::Vector3d* normal) {
  // The wall lies in the vertical plane through a and b; intersect that plane,
  // then keep the hit if it falls inside the segment (s in [0, 1]) and between
  // the heights.
  const Eigen::Vector2d ab = w.b - w.a;
  const double len = ab.norm();
  if (len <= 0.0) {
    return std::nullopt;
  }
  const Eigen::Vector2d n2(-ab.y() / len, ab.x() / len);
  const double nd = n2.x() * d.x() + n2.y() * d.y();
  if (std::abs(nd) < kParallelEps) {
    return std::nullopt;
  }
  const double t = (n2.dot(w.a) - (n2.x() * o.x() + n2.y() * o.y())) / nd;
  if (!(t > t_min && t <= t_max)) {
    return std::nullopt;
  }
  const Eigen::Vector3d p = o + t * d;
  const double s = (Eigen::Vector2d(p.x(), p.y()) - w.a).dot(ab) / (len * len);
  if (s < 0.0 || s > 1.0 || p.z() < w.z0 || p.z() > w.z1) {
    return std::nullopt;
  }
  if (normal) {
    *normal = Eigen::Vector3d(n2.x(), n2.y(), 0.0);
  }
  return t;
}

std::optional<double> intersectBox(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                   double t_min, double t_max, Eigen::Vector3d* normal) {
  // Slab method (Kay & Kajiya 1986) in the box frame: rotate the ray by -yaw
  // about the box centre, intersect the three axis-aligned slabs.
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d r = o - b.center;
  const Eigen::Vector3d ob(c * r.x() + s * r.y(), -s * r.x() + c * r.y(), r.z());
  const Eigen::Vector3d db(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  double t_near = -std::numeric_limits<double>::infinity();
  double t_far = std::numeric_limits<double>::infinity();
  int axis_near = -1, axis_far = -1;
  double sign_near = 0.0, sign_far = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double h = b.half_extents[i];
    if (std::abs(db[i]) < kParallelEps) {
      if (ob[i] < -h || ob[i] > h) {
        return std::nullopt;
      }
      continue;
    }
    double t0 = (-h - ob[i]) / db[i];
    double t1 = (h - ob[i]) / db[i];
    // Entering through the -h face when moving in +i, so its outward normal is -e_i.
    double s0 = -1.0, s1 = 1.0;
    if (t0 > t1) {
      std::swap(t0, t1);
      std::swap(s0, s1);
    }
    if (t0 > t_near) {
      t_near = t0;
      axis_near = i;
      sign_near = s0;
    }
    if (t1 < t_far) {
      t_far = t1;
      axis_far = i;
      sign_far = s1;
    }
    if (t_near > t_far) {
      return std::nullopt;
    }
  }
  double t;
  int axis;
  double sign;
  if (t_near > t_min) {
    t = t_near;
    axis = axis_near;
    sign = sign_near;
  } else {
    t = t_far;  // the origin is inside the box
    axis = axis_far;
    sign = sign_far;
  }
  if (axis < 0 || !(t > t_min && t <= t_max)) {
    return std::nullopt;
  }
  if (normal) {
    Eigen::Vector3d nb = Eigen::Vector3d::Zero();
    nb[axis] = sign;
    *normal = Eigen::Vector3d(c * nb.x() - s * nb.y(), s * nb.x() + c * nb.y(), nb.z());
  }
  return t;
}

std::optional<double> intersectCylinder(const Cylinder& cyl, const Eigen::Vector3d& o,
                                        const Eigen::Vector3d& d, double t_min, double t_max,
                                        Eigen::Vector3d* normal) {
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d best_n = Eigen::Vector3d::Zero();
  // Side: |(o + t d)_xy - c|^2 = r^2, a quadratic a t^2 + 2 h t + k = 0. The
  // roots use the cancellation-free form q = -(h + sign(h) sqrt(disc)),
  // t = q / a and t = k / q (Numerical Recipes 5.6).
  const double ox = o.x() - cyl.center.x(), oy = o.y() - cyl.center.y();
  const double a = d.x() * d.x() + d.y() * d.y();
  if (a > kParallelEps) {
    const double h = ox * d.x() + oy * d.y();
    const double k = ox * ox + oy * oy - cyl.radius * cyl.radius;
    const double disc = h * h - a * k;
    if (disc >= 0.0) {
      const double q = -(h + std::copysign(std::sqrt(disc), h));
      double roots[2] = {q / a, q != 0.0 ? k / q : q / a};
      if (roots[0] > roots[1]) {
        std::swap(roots[0], roots[1]);
      }
      for (double t : roots) {
        if (!(t > t_min && t <= t_max) || t >= best) {
          continue;
        }
        const double z = o.z() + t * d.z();
        if (z < cyl.z0 || z > cyl.z1) {
          continue;
        }
        best = t;
        best_n = Eigen::Vector3d(ox + t * d.x(), oy + t * d.y(), 0.0) / cyl.radius;
        break;
      }
    }
  }
  // Caps: the discs z = z0 and z = z1.
  if (std::abs(d.z()) > kParallelEps) {
    for (const double zc : {cyl.z0, cyl.z1}) {
      const double t = (zc - o.z()) / d.z();
      if (!(t > t_min && t <= t_max) || t >= best) {
        continue;
      }
      const double x = ox + t * d.x(), y = oy + t * d.y();
      if (x * x + y * y > cyl.radius * cyl.radius) {
        continue;
      }
      best = t;
      best_n = Eigen::Vector3d(0.0, 0.0, zc == cyl.z1 ? 1.0 : -1.0);
    }
  }
  if (!std::isfinite(best)) {
    return std::nullopt;
  }
  if (normal) {
    *normal = best_n.normalized();
  }
  return best;
}

std::optional<Hit> World::raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                  double max_range, double min_range) const {
  double best = max_range;
  bool found = false;
  Eigen::Vector3d best_n = Eigen::Vector3d::UnitZ();
  int best_m = 0;
  Eigen::Vector3d n;
  auto consider = [&](std::optional<double> t, int material) {
    if (t && *t <= best) {
      best = *t;
      best_n = n;
      best_m = material;
      found = true;
    }
  };
  for (const Plane& p : planes_) {
    consider(intersectPlane(p, origin, direction, min_range, best, &n), p.material);
  }
  for (const Wall& w : walls_) {
    consider(intersectWall(w, origin, direction, min_range, best, &n), w.material);
  }
  for (const Box& b : boxes_) {
    // Bounding-sphere rejection: the distance from the centre to the ray line.
    const Eigen::Vector3d r = b.center - origin;
    const double along = r.dot(direction);
    const double rad2 = b.half_extents.squaredNorm();
    if (along < -std::sqrt(rad2) || (r - along * direction).squaredNorm() > rad2) {
      continue;
    }
    consider(intersectBox(b, origin, direction, min_range, best, &n), b.material);
  }
  for (const Cylinder& c : cylinders_) {
    // 2D rejection: the horizontal distance from the axis to the ray's ground track.
    const Eigen::Vector2d r(c.center.x() - origin.x(), c.center.y() - origin.y());
    const Eigen::Vector2d d2(direction.x(), direction.y());
    const double dn = d2.norm();
    if (dn > 1e-9) {
      const double cross = std::abs(r.x() * d2.y() - r.y() * d2.x()) / dn;
      if (cross > c.radius ||
          (r.dot(d2) < -c.radius * dn && r.squaredNorm() > c.radius * c.radius)) {
        continue;
      }
    }
    consider(intersectCylinder(c, origin, direction, min_range, best, &n), c.material);
  }
  if (!found) {
    return std::nullopt;
  }
  Hit hit;
  hit.range = best;
  hit.point = origin + best * direction;
  hit.normal = best_n.dot(direction) > 0.0 ? -best_n : best_n;
  hit.material = best_m;
  return hit;
}

double World::groundHeight(double x, double y) const {
  double best = std::numeric_limits<double>::infinity();
  for (const Plane& p : planes_) {
    if (p.normal.z() < 0.5) {
      continue;  // not a ground-like plane
    }
    const double z = (p.offset - p.normal.x() * x - p.normal.y() * y) / p.normal.z();
    best = std::min(best, z);
  }
  return std::isfinite(best) ? best : 0.0;
}

}  // namespace omnimapper::sim
