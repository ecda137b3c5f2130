#include "omnimapper/plugins/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <limits>

#include "omnimapper/core/graph/variable.h"
#include "omnimapper/plugins/vocabulary.h"

namespace omnimapper::plugins {

namespace {

double cross2(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// The foot of the origin on the plane and the plane's tangent basis: the 2D
// frame of projectToPlane / liftFromPlane.
struct PlaneFrame {
  Eigen::Vector3d origin;
  Eigen::Matrix<double, 3, 2> B;
  explicit PlaneFrame(const Eigen::Vector4d& plane) {
    const Eigen::Vector3d n = plane.head<3>().normalized();
    origin = -plane(3) / plane.head<3>().norm() * n;
    B = core::planeTangentBasis(n);
  }
};

}  // namespace

// Total least squares: minimising sum (n . p_i + d)^2 over unit n gives
// d = -n . c and n the eigenvector of the smallest eigenvalue of the scatter
// matrix S (Pearson 1901; Weingarten et al., "Probabilistic plane fitting in
// 3D and an application to robotic mapping", ICRA 2004, eq. 4); that
// eigenvalue is the residual sum of squares.
Result<PlaneFit> fitPlane(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) {
    return core::Status::Error("fitPlane: " + std::to_string(points.size()) +
                               " points, need at least 3");
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) return core::Status::Error("fitPlane: a point is not finite");
    sum += p;
  }
  PlaneFit f;
  f.count = points.size();
  f.centroid = sum / static_cast<double>(points.size());
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - f.centroid;
    f.scatter += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(f.scatter);
  const Eigen::Vector3d ev = es.eigenvalues();  // ascending
  if (!(ev(1) > 1e-12 * std::max(1.0, ev(2)))) {
    return core::Status::Error("fitPlane: the points are collinear");
  }
  f.normal = es.eigenvectors().col(0).normalized();
  f.d = -f.normal.dot(f.centroid);
  if (f.d < 0.0) {
    f.normal = -f.normal;
    f.d = -f.d;
  }
  f.rms = std::sqrt(std::max(0.0, ev(0)) / static_cast<double>(points.size()));
  f.hull = liftFromPlane(convexHull2d(projectToPlane(points, f.coefficients())), f.coefficients());
  return f;
}

PlaneFit transformPlane(const core::Pose3& T_a_b, const PlaneFit& b) {
  const Eigen::Matrix3d R = T_a_b.rotationMatrix();
  const Eigen::Vector3d& t = T_a_b.translation();
  PlaneFit a = b;
  a.normal = (R * b.normal).normalized();
  a.d = b.d - a.normal.dot(t);
  a.centroid = R * b.centroid + t;
  a.scatter = R * b.scatter * R.transpose();
  for (Eigen::Vector3d& p : a.hull) p = R * p + t;
  return a;
}

PlaneFit flipPlane(const PlaneFit& plane) {
  PlaneFit f = plane;
  f.normal = -f.normal;
  f.d = -f.d;
  std::reverse(f.hull.begin(), f.hull.end());
  return f;
}

// Fisher information of the plane from its inliers: r_i = n . p_i + d with
// iid N(0, sigma^2) noise along the normal; under the Plane3 retraction
// (n + B delta_n, d + delta_d) dr_i/d(delta) = [p_i^T B, 1], so
// H = sigma^-2 sum J_i^T J_i = sigma^-2 [B^T M B, N B^T c; N c^T B, N] with
// M = sum p_i p_i^T = S + N c c^T (the same information Pathak et al.,
// "Fast registration based on noisy planes with unknown correspondences for
// 3-D mapping", T-RO 2010, eq. 12 derive for (n, d)). Cov = H^-1. The residual
// RMS estimates sigma; point_sigma floors it (a perfect synthetic plane).
Eigen::Matrix3d planeCovariance(const PlaneFit& plane, const PlaneNoiseOptions& o) {
  const double N = static_cast<double>(std::max<std::size_t>(plane.count, 3));
  const double sigma = std::max(plane.rms, o.point_sigma);
  const Eigen::Matrix<double, 3, 2> B = core::planeTangentBasis(plane.normal);
  const Eigen::Matrix3d M = plane.scatter + N * plane.centroid * plane.centroid.transpose();
  Eigen::Matrix3d H;
  H.topLeftCorner<2, 2>() = B.transpose() * M * B;
  H.topRightCorner<2, 1>() = N * B.transpose() * plane.centroid;
  H.bottomLeftCorner<1, 2>() = H.topRightCorner<2, 1>().transpose();
  H(2, 2) = N;
  H /= sigma * sigma;
  Eigen::Matrix3d cov;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (lu.isInvertible()) {
    cov = lu.inverse();
  } else {
    cov = Eigen::Matrix3d::Identity();  // a degenerate fit: it tells nothing
  }
  cov(0, 0) += o.min_sigma_angle * o.min_sigma_angle;
  cov(1, 1) += o.min_sigma_angle * o.min_sigma_angle;
  cov(2, 2) += o.min_sigma_distance * o.min_sigma_distance;
  return 0.5 * (cov + cov.transpose());
}

// ---- convex boundaries -----------------------------------------------------

std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  pts.erase(std::unique(pts.begin(), pts.end()), pts.end());
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Eigen::Vector2d& p : pts) {  // lower chain
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, lo = k + 1; i-- > 0;) {  // upper chain
    while (k >= lo && cross2(hull[k - 2], hull[k - 1], pts[i]) <= 0) --k;
    hull[k++] = pts[i];
  }
  hull.resize(k - 1);  // the last point repeats the first
  return hull;
}

double polygonArea(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0, n = poly.size(); i < n; ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % n];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// Sutherland & Hodgman, "Reentrant polygon clipping", CACM 1974: clip `a` by
// each edge of the convex `b` in turn (inside = left of the ccw edge).
std::vector<Eigen::Vector2d> intersectConvex(const std::vector<Eigen::Vector2d>& a,
                                             const std::vector<Eigen::Vector2d>& b) {
  if (a.size() < 3 || b.size() < 3) return {};
  std::vector<Eigen::Vector2d> out = a;
  for (std::size_t i = 0; i < b.size() && !out.empty(); ++i) {
    const Eigen::Vector2d& e0 = b[i];
    const Eigen::Vector2d& e1 = b[(i + 1) % b.size()];
    const std::vector<Eigen::Vector2d> in = std::move(out);
    out.clear();
    for (std::size_t j = 0; j < in.size(); ++j) {
      const Eigen::Vector2d& p = in[j];
      const Eigen::Vector2d& q = in[(j + 1) % in.size()];
      const double sp = cross2(e0, e1, p), sq = cross2(e0, e1, q);
      if (sp >= 0) out.push_back(p);
      if ((sp >= 0) != (sq >= 0)) out.push_back(p + (q - p) * (sp / (sp - sq)));
    }
  }
  if (out.size() < 3) return {};
  return out;
}

std::vector<Eigen::Vector2d> projectToPlane(const std::vector<Eigen::Vector3d>& points,
                                            const Eigen::Vector4d& plane) {
  const PlaneFrame f(plane);
  std::vector<Eigen::Vector2d> out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(f.B.transpose() * (p - f.origin));
  return out;
}

std::vector<Eigen::Vector3d> liftFromPlane(const std::vector<Eigen::Vector2d>& points,
                                           const Eigen::Vector4d& plane) {
  const PlaneFrame f(plane);
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const Eigen::Vector2d& q : points) out.push_back(f.origin + f.B * q);
  return out;
}

double hullOverlap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                   const Eigen::Vector4d& plane) {
  const std::vector<Eigen::Vector2d> pa = convexHull2d(projectToPlane(a, plane));
  const std::vector<Eigen::Vector2d> pb = convexHull2d(projectToPlane(b, plane));
  const double area_a = polygonArea(pa), area_b = polygonArea(pb);
  const double smaller = std::min(area_a, area_b);
  if (!(smaller > 0.0)) return 0.0;
  return std::min(1.0, polygonArea(intersectConvex(pa, pb)) / smaller);
}

// ---- data association ------------------------------------------------------

std::optional<std::size_t> associatePlane(const PlaneFit& m,
                                          const std::vector<PlaneLandmark>& landmarks,
                                          const PlaneAssociationOptions& o) {
  std::optional<std::size_t> best;
  double best_score = std::numeric_limits<double>::infinity();
  const double cos_max = std::cos(o.max_angle);
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const Eigen::Vector4d& l = landmarks[i].plane;
    const Eigen::Vector3d n = l.head<3>().normalized();
    const double c = std::clamp(n.dot(m.normal), -1.0, 1.0);
    if (c < cos_max) continue;  // oriented: the far side of a wall is another surface
    const double dist = std::abs(n.dot(m.centroid) + l(3) / l.head<3>().norm());
    if (dist > o.max_distance) continue;
    if (o.min_overlap > 0.0 && hullOverlap(landmarks[i].hull, m.hull, l) < o.min_overlap) continue;
    const double score = std::acos(c) / o.max_angle + dist / o.max_distance;
    if (score < best_score) {
      best_score = score;
      best = i;
    }
  }
  return best;
}

std::vector<Eigen::Vector3d> mergeHulls(const std::vector<Eigen::Vector3d>& landmark_hull,
                                        const std::vector<Eigen::Vector3d>& measured_hull,
                                        const Eigen::Vector4d& plane) {
  std::vector<Eigen::Vector3d> all = landmark_hull;
  all.insert(all.end(), measured_hull.begin(), measured_hull.end());
  return liftFromPlane(convexHull2d(projectToPlane(all, plane)), plane);
}

}  // namespace omnimapper::plugins
