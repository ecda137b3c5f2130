// Rigid 3D registration: point-to-point ICP, point-to-plane ICP and GICP
// (Segal, Haehnel, Thrun, "Generalized-ICP", RSS 2009), solved by
// Gauss-Newton or Levenberg-Marquardt on SE(3) with robust kernels.
//
// Frames: align() returns T_target_source, the pose that maps source points
// into the target frame (p_target = T_target_source * p_source).
//
// Tangent convention (information, covariance, solver updates): a 6-vector
// (v, w) = (translation, rotation) of the right perturbation
//   T (+) (v, w) = (R Exp(w), t + R v),
// the convention of core::Pose3::retract / localCoordinates, so the 6x6
// covariance can be used as the noise of a relative-pose factor directly.
//
// Outcomes are data (converged, iterations, fitness, rmse, covariance); only
// input that cannot be registered (an empty / too small / all-NaN cloud, a
// method the clouds were not prepared for, invalid options) is a Status error.
// Degenerate geometry (a flat floor, a corridor) is not an error: the update
// is confined to the observable subspace and the covariance is inflated
// along the unobservable directions.
//
// Threads: single-threaded; all functions are reentrant (no shared state).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/registration/cloud.h"
#include "omnimapper/registration/kd_tree.h"
#include "omnimapper/registration/robust_kernel.h"
#include "omnimapper/registration/voxel_hash_map.h"

namespace omnimapper::registration {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

enum class Method { kPointToPoint, kPointToPlane, kGicp };
/// "point_to_point", "point_to_plane", "gicp".
const char* toString(Method method);
core::Result<Method> parseMethod(const std::string& text);

enum class Solver { kGaussNewton, kLevenbergMarquardt };

/// How a cloud is prepared (once) for registration.
struct PrepareOptions {
  /// Neighbours for normals / covariances (>= 3). GICP papers use ~20.
  std::size_t num_neighbors = 20;
  /// Smallest regularised eigenvalue (Segal et al.: the plane's "epsilon"), > 0, < 1.
  double covariance_epsilon = 1e-3;
  /// Compute normals (point_to_plane targets) / covariances (GICP, both clouds).
  bool normals = false;
  bool covariances = false;
  /// Fewer finite points than this is an error (>= 1).
  std::size_t min_points = 20;

  core::Status validate() const;
  /// What `method` needs: normals for point_to_plane, covariances for gicp.
  static PrepareOptions forMethod(Method method);
};

/// A cloud ready to be a registration source or target: finite points, a
/// k-d tree, and (as asked) normals and covariances, computed once.
/// Move-only; immutable after create(), safe to share between threads.
class PreparedCloud {
 public:
  /// Drops non-finite points (counted), checks the size, builds the tree and
  /// the local geometry. `what` names the cloud in errors ("source", a file).
  static core::Result<PreparedCloud> create(Points points, const PrepareOptions& options,
                                            const std::string& what);

  const Points& points() const { return points_; }
  std::size_t size() const { return points_.size(); }
  /// Empty unless prepared with normals / covariances.
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }
  const std::vector<Eigen::Matrix3d>& covariances() const { return covariances_; }
  const KdTree& tree() const { return *tree_; }
  /// Non-finite points dropped by create().
  std::size_t droppedNan() const { return dropped_nan_; }

 private:
  PreparedCloud() = default;
  Points points_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<Eigen::Matrix3d> covariances_;
  std::unique_ptr<KdTree> tree_;
  std::size_t dropped_nan_ = 0;
};

struct RegistrationOptions {
  Method method = Method::kGicp;
  Solver solver = Solver::kLevenbergMarquardt;
  /// Correspondences farther apart than this (m, > 0) are ignored; it is
  /// also the inlier threshold of fitness and rmse.
  double max_correspondence_distance = 1.0;
  /// Iteration cap (>= 1); one iteration = one correspondence search and
  /// 1..max_inner_iterations updates at those correspondences.
  int max_iterations = 64;
  /// Updates per correspondence search (>= 1). Further updates reuse the
  /// search (and GICP's per-correspondence weights, as PCL's GICP does in
  /// its inner optimisation) while each step is above the epsilons and moves
  /// no source point by more than reuse_distance (m, >= 0; bounded by
  /// |v| + |w| * the source's largest range). 1 = a search before every update.
  /// Several are worth it with a robust kernel, whose reweighting needs
  /// more updates than the neighbours need searches.
  int max_inner_iterations = 1;
  double reuse_distance = 0.05;
  /// Robust kernel and its width (> 0): metres for point_to_point and
  /// point_to_plane, the Mahalanobis norm of the GICP residual for gicp.
  Kernel kernel = Kernel::kNone;
  double kernel_scale = 1.0;
  /// With a kernel: first iterate without it until converged, then with it.
  /// A narrow kernel down-weights the far correspondences of a poor initial
  /// guess and makes the first steps short; the plain phase converges in a
  /// few iterations and the kernel then only refines.
  bool kernel_warmup = false;
  /// Converged when an accepted update moves less than both (m, rad; >= 0).
  /// The defaults (1 mm, 0.1 deg) are small_gicp's.
  double translation_epsilon = 1e-3;
  double rotation_epsilon = 0.1 * 3.14159265358979323846 / 180.0;
  /// LM: initial damping (> 0), relative to the mean diagonal of J^T W J.
  double lm_initial_lambda = 1e-6;
  /// A direction of J^T W J whose eigenvalue is below this fraction of the
  /// largest (0 < x < 1) is unobservable: no update along it, and its
  /// covariance is degenerate_variance.
  double degenerate_eigen_ratio = 1e-6;
  /// Variance given to unobservable directions (m^2 or rad^2, > 0).
  double degenerate_variance = 1e4;

  core::Status validate() const;
};

struct RegistrationResult {
  /// p_target = T_target_source * p_source.
  Eigen::Isometry3d T_target_source = Eigen::Isometry3d::Identity();
  /// The first update after the last correspondence search was below the
  /// epsilons, or no update lowered the cost (false: iteration cap reached,
  /// or too few correspondences to continue).
  bool converged = false;
  /// Correspondence searches made, and updates (linearisations) solved.
  int iterations = 0;
  int updates = 0;
  /// Source points with a target point within max_correspondence_distance,
  /// their fraction of the source (fitness, 0..1), and the RMS of their
  /// point-to-point distances at the final pose (m; 0 without inliers). The
  /// correspondences are those of the last search: when converged, that was
  /// within the epsilons of the final pose; otherwise they are searched again
  /// at the final pose.
  std::size_t num_source = 0;
  std::size_t num_inliers = 0;
  double fitness = 0.0;
  double rmse = 0.0;
  /// J^T W J at the final pose (robust weights applied), tangent order
  /// (v, w). Units follow the method's weighting (1/m^2 for point_to_point).
  Matrix6d information = Matrix6d::Zero();
  /// sigma^2 (J^T W J)^-1 with sigma^2 = (weighted squared error) / (m - 6)
  /// over m scalar residuals (m^2, rad^2), and degenerate_variance along
  /// directions with no information. Point-to-point information cannot see
  /// sliding along a plane (every match constrains all 3 axes); use
  /// point_to_plane or gicp when the covariance matters.
  Matrix6d covariance = Matrix6d::Identity();
  /// Number of unobservable directions found at the final pose (0..6).
  int degenerate_directions = 0;
};

/// Registers `source` onto `target` from `T_target_source_init`.
/// Errors: invalid options; target without normals for point_to_plane;
/// target or source without covariances for gicp.
core::Result<RegistrationResult> align(const PreparedCloud& target, const PreparedCloud& source,
                                       const Eigen::Isometry3d& T_target_source_init,
                                       const RegistrationOptions& options);

/// Registration of `source` (finite points) against a VoxelHashMap
/// (KISS-ICP's registration step): T_map_source. options.method is
/// point_to_point, or point_to_plane: each match to a planar voxel uses that
/// voxel's normal, matches to other voxels stay point-to-point (the map must
/// keep normals, VoxelHashMapOptions::normals). max_correspondence_distance
/// should not exceed the map's voxel size (the search covers 27 voxels).
/// Errors: invalid options, gicp, point_to_plane on a map without normals,
/// an empty map, fewer than `min_points` source points.
core::Result<RegistrationResult> alignToMap(const VoxelHashMap& map, const Points& source,
                                            const Eigen::Isometry3d& T_map_source_init,
                                            const RegistrationOptions& options,
                                            std::size_t min_points = 20);

}  // namespace omnimapper::registration
