// 2D scan matching: point-to-line ICP (Censi, "An ICP variant using a
// point-to-line metric", ICRA 2008) with a closed-form step, outlier
// trimming and a covariance estimate, and a correlative search for the
// initial guess (Olson, "Real-time correlative scan matching", ICRA 2009),
// multi-resolution with branch and bound. Used by the scan_matcher_2d plugin
// for scan-to-submap tracking and loop closure; usable on its own.
//
// Frames: a match estimates T_ref_src, the pose of the source scan's frame in
// the reference's frame (p_ref = T_ref_src * p_src). Units: metres, radians.
// Everything here is a pure function or an immutable value once built, safe
// to use from several threads on distinct objects (a ReferenceCloud and a
// CorrelativeGrid may be shared read-only).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/data/sensor_data.h"

namespace omnimapper::plugins::scan2d {

using Points = std::vector<Eigen::Vector2d>;

/// The valid returns of `scan` with min_range <= r <= max_range (and below
/// the scan's own max range), in the sensor frame.
Points scanToPoints(const core::LaserScan& scan, double min_range, double max_range);
/// One point per occupied `cell` x `cell` square (the centroid of its points),
/// in first-seen order. cell <= 0 returns the input.
Points voxelDownsample(const Points& points, double cell);
/// p -> T * p for every point.
Points transform(const core::Pose2& T, const Points& points);

/// A reference (a scan or a submap) prepared for point-to-line matching:
/// the points, a normal per point from the PCA of its neighbours within
/// `normal_radius` (none where the neighbourhood is too small or not
/// line-like), and a hash grid for radius queries.
class ReferenceCloud {
 public:
  ReferenceCloud() = default;
  ReferenceCloud(Points points, double normal_radius);

  const Points& points() const { return points_; }
  const Points& normals() const { return normals_; }
  bool hasNormal(std::size_t i) const { return has_normal_[i] != 0; }
  std::size_t size() const { return points_.size(); }
  std::size_t numWithNormal() const { return num_normals_; }
  /// Index of the nearest point with a normal within `radius` of q, or -1.
  /// radius must be <= the cell size (= normal_radius, at least 0.05 m) x 2.
  int nearestWithNormal(const Eigen::Vector2d& q, double radius, double* distance2) const;
  /// Index of the nearest point within `radius`, or -1 (same limit).
  int nearest(const Eigen::Vector2d& q, double radius, double* distance2) const;
  double cellSize() const { return cell_; }

 private:
  std::int64_t keyOf(std::int64_t ix, std::int64_t iy) const { return ix * 73856093LL ^ iy * 19349663LL; }
  template <typename Accept>
  int nearestIf(const Eigen::Vector2d& q, double radius, double* distance2, Accept accept) const;

  Points points_;
  Points normals_;
  std::vector<std::uint8_t> has_normal_;
  std::size_t num_normals_ = 0;
  double cell_ = 0.1;
  std::unordered_map<std::int64_t, std::vector<std::uint32_t>> grid_;
};

struct IcpOptions {
  int max_iterations = 40;
  /// Correspondence gate, m: starts at the first value and shrinks
  /// geometrically (x0.7 per iteration) to the second.
  double max_correspondence_distance = 0.5;
  double min_correspondence_distance = 0.1;
  /// Keep this fraction of the correspondences with the smallest residuals
  /// (trimmed ICP; 1 keeps all). In (0, 1].
  double trim_fraction = 0.9;
  /// Converged when an iteration moves less than these (m, rad).
  double epsilon_translation = 1e-5;
  double epsilon_rotation = 1e-5;
  /// Fewer correspondences than this: failure.
  int min_correspondences = 10;
  /// Point-to-line residual standard deviation never assumed below this (m);
  /// keeps the covariance honest when the fit is (nearly) perfect.
  double residual_sigma_floor = 0.01;
  /// Distance under which a source point counts as an inlier (fitness), m.
  double inlier_distance = 0.1;
  /// Smallest / largest eigenvalue of the normal-equation matrix (scaled so
  /// rotation is measured at 1 m) below which the problem is degenerate.
  double degeneracy_ratio = 1e-3;
};

struct MatchResult {
  bool ok = false;
  std::string failure;        ///< why, when !ok
  core::Pose2 T_ref_src;      ///< the estimate (the guess when !ok)
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< of (x, y, theta) in the ref frame
  int iterations = 0;
  int correspondences = 0;
  double rms_residual = 0.0;     ///< point-to-line, m, over the kept correspondences
  double inlier_fraction = 0.0;  ///< source points within inlier_distance of the reference
  bool degenerate = false;       ///< a direction is unconstrained (corridor): covariance inflated there
  double score = 0.0;            ///< correlative score of the start, when one ran (0..1)
};

/// Point-to-line ICP of `source` onto `reference` from `guess`. Each
/// iteration matches every source point to the nearest reference point with a
/// normal, trims, and solves the point-to-line problem exactly (closed form,
/// Censi 2008 sec. IV: a quadratic in (t, cos, sin) under cos^2 + sin^2 = 1,
/// a quartic in the Lagrange multiplier). The covariance is
/// sigma^2 (J^T J)^-1 at the solution (sigma^2 the residual variance, floored);
/// degenerate directions get a huge variance instead of a confident value.
MatchResult icpPointToLine(const ReferenceCloud& reference, const Points& source,
                           const core::Pose2& guess, const IcpOptions& options);

struct CorrelativeOptions {
  double linear_window = 0.5;             ///< search +- this around the guess, m
  double angular_window = 20.0 * M_PI / 180.0;  ///< +- this, rad
  double resolution = 0.03;               ///< fine grid cell and translation step, m
  double sigma = 0.05;                    ///< likelihood kernel width, m (Olson eq. 5)
  int coarse_factor = 8;                  ///< coarse cell = resolution * this (branch and bound)
  /// Angular step; 0: the largest step that moves a point at the 90th-percentile range of
  /// the source by at most one cell.
  double angular_step = 0.0;
};

struct CorrelativeResult {
  bool ok = false;
  core::Pose2 T_ref_src;
  double score = 0.0;  ///< mean likelihood of the source points, 0..1
};

/// A likelihood lookup table of a reference (Olson 2009 sec. III): each cell
/// holds exp(-d^2 / 2 sigma^2), d the distance to the nearest reference point
/// (cut at 3 sigma), plus a coarse table whose cells hold the maximum of the
/// fine cells they can reach, so coarse scores bound fine ones.
class CorrelativeGrid {
 public:
  /// Default cell budget: 2^24 cells, 12 bytes each while building (fine,
  /// coarse and one scratch table of floats), 192 MiB.
  static constexpr std::size_t kDefaultMaxCells = std::size_t{1} << 24;
  /// Covers the reference's extent plus `margin`, but never more than
  /// `max_cells` cells: a larger extent (a far outlier, a corrupt pose) is cut
  /// to the square of that many cells centred on the reference frame's origin
  /// (where the scans being matched are), and clipped() says so.
  CorrelativeGrid(const Points& reference, const CorrelativeOptions& options, double margin,
                  std::size_t max_cells = kDefaultMaxCells);
  /// True when the extent was cut to the cell budget.
  bool clipped() const { return clipped_; }
  double fine(const Eigen::Vector2d& p) const;
  /// Max of the fine values over the coarse_factor x coarse_factor block of
  /// cells whose lower-left corner holds p.
  double coarse(const Eigen::Vector2d& p) const;
  const CorrelativeOptions& options() const { return options_; }
  /// The integer cell of p (floor((p - origin) / resolution)), unbounded: the
  /// search moves points by whole cells, so it converts each point once and
  /// then adds integer offsets. Far or non-finite points give a cell that
  /// every lookup treats as outside.
  void cellIndex(const Eigen::Vector2d& p, int* ix, int* iy) const {
    const double fx = std::floor((p.x() - origin_.x()) / options_.resolution);
    const double fy = std::floor((p.y() - origin_.y()) / options_.resolution);
    constexpr double kFar = 1 << 28;  // |offsets| stay far below; no int overflow
    *ix = fx > -kFar && fx < kFar ? static_cast<int>(fx) : -(1 << 29);
    *iy = fy > -kFar && fy < kFar ? static_cast<int>(fy) : -(1 << 29);
  }
  /// fine() / coarse() of a cell; 0 outside the grid.
  float fineAt(int ix, int iy) const {
    return static_cast<unsigned>(ix) < static_cast<unsigned>(width_) &&
                   static_cast<unsigned>(iy) < static_cast<unsigned>(height_)
               ? fine_[static_cast<std::size_t>(iy) * width_ + ix]
               : 0.0f;
  }
  float coarseAt(int ix, int iy) const {
    return static_cast<unsigned>(ix) < static_cast<unsigned>(width_) &&
                   static_cast<unsigned>(iy) < static_cast<unsigned>(height_)
               ? coarse_[static_cast<std::size_t>(iy) * width_ + ix]
               : 0.0f;
  }

 private:
  bool cellOf(const Eigen::Vector2d& p, int* ix, int* iy) const;

  CorrelativeOptions options_;
  Eigen::Vector2d origin_;
  int width_ = 0, height_ = 0;
  bool clipped_ = false;
  std::vector<float> fine_, coarse_;
};

/// The pose in the search window with the highest score (exhaustive over the
/// window at the grid's resolution, pruned by branch and bound: a coarse
/// candidate is refined only while its bound beats the best fine score).
CorrelativeResult correlativeSearch(const CorrelativeGrid& grid, const Points& source,
                                    const core::Pose2& guess);
/// The same over a window of +- linear_window (m) and +- angular_window (rad)
/// instead of the grid's options (at most the grid's margin is meaningful).
CorrelativeResult correlativeSearch(const CorrelativeGrid& grid, const Points& source,
                                    const core::Pose2& guess, double linear_window,
                                    double angular_window);

}  // namespace omnimapper::plugins::scan2d
