// Trajectory alignment: the similarity transform that maps the estimate's
// world frame onto the ground truth's, T_gtworld_estworld.
//
// Modes: kNone (identity); kSE3 and kSim3, the least-squares fit of the
// positions by Umeyama (IEEE PAMI 13(4), 1991) without and with scale; kOrigin,
// which maps the first estimated pose exactly onto the first ground-truth pose
// (evo's --align_origin). The fit uses positions only, as evo and TUM's
// evaluate_ate do.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"

namespace omnimapper::eval {

enum class AlignmentMode { kNone, kSE3, kSim3, kOrigin };

/// "none", "se3", "sim3", "origin".
const char* alignmentModeName(AlignmentMode mode);
core::Result<AlignmentMode> parseAlignmentMode(const std::string& name);

/// x -> scale * rotation * x + translation.
struct Similarity3 {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double scale = 1.0;

  /// Exactly the identity (no rounding), e.g. kNone or identical inputs.
  bool isIdentity() const {
    return scale == 1.0 && translation.isZero(0.0) && rotation == Eigen::Matrix3d::Identity();
  }
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const {
    return scale * (rotation * p) + translation;
  }
  /// The pose re-expressed in the target frame: rotation R * R_p, position apply(t_p).
  core::Pose3 apply(const core::Pose3& p) const {
    return core::Pose3(Eigen::Matrix3d(rotation * p.rotationMatrix()), apply(p.translation()));
  }
};

/// Umeyama's least-squares (R, t, s) minimising sum_i |dst_i - (s R src_i + t)|^2
/// (s = 1 unless with_scale). Fails when the columns differ in number, there are fewer
/// than 2 points, or the points are degenerate (the cross-covariance has rank < 2, e.g.
/// all on one line, or all source points coincide).
core::Result<Similarity3> umeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                                           bool with_scale);

/// The alignment of `est` onto `gt` (same length, associated pose by pose), fitted on
/// the first `first_n` pairs (0: all of them).
core::Result<Similarity3> computeAlignment(const std::vector<core::Pose3>& gt,
                                           const std::vector<core::Pose3>& est, AlignmentMode mode,
                                           std::size_t first_n = 0);

}  // namespace omnimapper::eval
