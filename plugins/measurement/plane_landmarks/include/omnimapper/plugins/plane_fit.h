// PlaneFit and the plane geometry the plane_landmarks plugins share: the
// least-squares fit of a plane to its inlier points with the fit's
// covariance, frame changes, convex boundaries (hulls) and their overlap,
// and data association of a measured plane with the known landmarks.
// Eigen only (no PCL); docs/plane_frames.md has the conventions:
//
//   a plane (n, d) of a frame F is {p in F : n . p + d = 0}, n a unit normal,
//   d in metres; a fit is oriented so that F's origin lies on the positive
//   side (d >= 0: the normal points towards the sensor that saw it).
//
// All functions are pure and thread-safe.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::plugins {

/// A plane fitted to `count` inlier points of one frame (sensor, base or
/// world; the holder knows which).
struct PlaneFit {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit
  double d = 0.0;                                      ///< m; n . p + d = 0
  std::size_t count = 0;                               ///< inlier points
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< of the inliers, m
  /// sum (p - centroid)(p - centroid)^T over the inliers, m^2.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  double rms = 0.0;  ///< RMS orthogonal distance of the inliers to the plane, m
  /// The convex boundary of the inliers projected onto the plane, counter-
  /// clockwise seen from the positive side; points on the plane, m.
  std::vector<Eigen::Vector3d> hull;

  Eigen::Vector4d coefficients() const { return {normal.x(), normal.y(), normal.z(), d}; }
  /// Signed distance of p to the plane (positive on the normal's side), m.
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

/// Total least squares fit (Pearson 1901; the normal is the eigenvector of the
/// smallest eigenvalue of the scatter matrix), oriented towards the origin,
/// with the convex hull of the projected points. Error for fewer than 3
/// points, non-finite points or collinear points (two zero eigenvalues).
core::Result<PlaneFit> fitPlane(const std::vector<Eigen::Vector3d>& points);

/// The same plane seen from frame a, given T_a_b and a plane of frame b:
/// n_a = R n_b, d_a = d_b - n_a . t, centroid, scatter (R S R^T) and hull moved.
/// The orientation is kept (not re-oriented towards a's origin).
PlaneFit transformPlane(const core::Pose3& T_a_b, const PlaneFit& plane_b);

/// (-n, -d): the same plane with the other orientation (hull order reversed).
PlaneFit flipPlane(const PlaneFit& plane);

/// Floors of the plane measurement noise (PlaneCovariance).
struct PlaneNoiseOptions {
  double point_sigma = 0.005;  ///< m, lowest per-point noise along the normal
  /// rad, added in quadrature to each normal axis. 1 deg / 2 cm: the floors
  /// that gave the best ATE on ICL-NUIM (docs/benchmarks.md).
  double min_sigma_angle = 1.0 * M_PI / 180.0;
  double min_sigma_distance = 0.02;  ///< m, added in quadrature to d
};

/// The 3x3 covariance of (normal on B(n), d) -- the coordinates of
/// core::PosePlaneFactor's error -- of a fit: the inverse Fisher information
/// of the inlier residuals r_i = n . p_i + d with sigma = max(rms,
/// point_sigma), J_i = [p_i^T B(n), 1], computed from the moments (count,
/// centroid, scatter) as sum p p^T = S + N c c^T; then the floors of `o` added
/// (they stand for the correlated errors the independent-point model ignores:
/// depth calibration, segmentation at the plane's border).
Eigen::Matrix3d planeCovariance(const PlaneFit& plane, const PlaneNoiseOptions& o);

// ---- convex boundaries ---------------------------------------------------

/// Convex hull (Andrew's monotone chain), counter-clockwise, without repeated
/// or collinear points; fewer than 3 distinct points are returned as they are.
std::vector<Eigen::Vector2d> convexHull2d(std::vector<Eigen::Vector2d> points);
/// Area of a simple polygon (shoelace), positive when counter-clockwise, m^2.
double polygonArea(const std::vector<Eigen::Vector2d>& polygon);
/// The intersection of two convex counter-clockwise polygons
/// (Sutherland-Hodgman clipping); empty when they do not overlap.
std::vector<Eigen::Vector2d> intersectConvex(const std::vector<Eigen::Vector2d>& a,
                                             const std::vector<Eigen::Vector2d>& b);
/// Points projected onto the plane (n, d), in the 2D coordinates of the
/// plane's tangent basis B(n) (core::planeTangentBasis) about the foot of the origin.
std::vector<Eigen::Vector2d> projectToPlane(const std::vector<Eigen::Vector3d>& points,
                                            const Eigen::Vector4d& plane);
/// 2D plane coordinates (projectToPlane) back to 3D points on the plane.
std::vector<Eigen::Vector3d> liftFromPlane(const std::vector<Eigen::Vector2d>& points,
                                           const Eigen::Vector4d& plane);
/// Area of the intersection of the two boundaries' convex hulls on `plane`
/// over the smaller of the two areas (0: disjoint, 1: one inside the other).
double hullOverlap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b,
                   const Eigen::Vector4d& plane);

// ---- data association ------------------------------------------------------

/// A plane landmark as the association sees it (world frame).
struct PlaneLandmark {
  core::Key key;
  Eigen::Vector4d plane = Eigen::Vector4d(0, 0, 1, 0);  ///< (n, d), the current estimate
  std::vector<Eigen::Vector3d> hull;                    ///< boundary seen so far, m
  std::size_t observations = 0;
};

struct PlaneAssociationOptions {
  double max_angle = 10.0 * M_PI / 180.0;  ///< rad, between the oriented normals
  double max_distance = 0.08;              ///< m, of the measured centroid from the landmark plane
  /// Hull overlap (hullOverlap) at least this; 0 turns the boundary test off.
  double min_overlap = 0.05;
};

/// The landmark a measured plane (world frame, oriented towards its sensor)
/// belongs to: among those passing all three gates -- normal angle, centroid
/// distance, boundary overlap (Trevor et al., "Planar surface SLAM with 3D
/// and 2D sensors", ICRA 2012, sec. III-B) -- the one with the smallest
/// angle/max_angle + distance/max_distance. nullopt: a new landmark.
std::optional<std::size_t> associatePlane(const PlaneFit& measured_world,
                                          const std::vector<PlaneLandmark>& landmarks,
                                          const PlaneAssociationOptions& o);

/// The landmark's hull grown by a measured boundary (both re-projected onto
/// the landmark's plane, then one convex hull), as Trevor et al. merge them.
std::vector<Eigen::Vector3d> mergeHulls(const std::vector<Eigen::Vector3d>& landmark_hull,
                                        const std::vector<Eigen::Vector3d>& measured_hull,
                                        const Eigen::Vector4d& plane);

}  // namespace omnimapper::plugins
