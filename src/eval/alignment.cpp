#include "omnimapper/eval/alignment.h"

#include "omnimapper/core/base/enum_names.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace omnimapper::eval {

namespace {
constexpr core::EnumName<AlignmentMode> kAlignmentNames[] = {{AlignmentMode::kNone, "none"},
                                                             {AlignmentMode::kSE3, "se3"},
                                                             {AlignmentMode::kSim3, "sim3"},
                                                             {AlignmentMode::kOrigin, "origin"}};
}  // namespace

const char* alignmentModeName(AlignmentMode mode) { return core::enumName(kAlignmentNames, mode); }

core::Result<AlignmentMode> parseAlignmentMode(const std::string& name) {
  return core::parseEnum(kAlignmentNames, name, "alignment");
}

core::Result<Similarity3> umeyamaAlignment(const Eigen::Matrix3Xd& src, const Eigen::Matrix3Xd& dst,
                                           bool with_scale) {
  if (src.cols() != dst.cols()) {
    return core::Status::Error("Umeyama alignment: " + std::to_string(src.cols()) + " source and " +
                               std::to_string(dst.cols()) + " target points");
  }
  const Eigen::Index n = src.cols();
  if (n < 2) {
    return core::Status::Error("Umeyama alignment: needs at least 2 point pairs, got " +
                               std::to_string(n));
  }
  // Identical point sets: the identity attains the zero residual, and Umeyama's solution is
  // unique for non-degenerate points, so return it exactly rather than up to rounding
  // (an evaluation of a trajectory against itself must give exactly 0).
  if (src == dst && n >= 3) {
    const Eigen::Matrix3Xd c = src.colwise() - src.rowwise().mean();
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd_self(c * c.transpose());
    if (svd_self.singularValues()(1) >
        std::numeric_limits<double>::epsilon() * std::max(1.0, svd_self.singularValues()(0))) {
      return Similarity3();
    }
  }
  const double inv_n = 1.0 / static_cast<double>(n);
  // Umeyama 1991, eqs. (34)-(38): means, source variance, cross-covariance.
  const Eigen::Vector3d mu_x = src.rowwise().mean();
  const Eigen::Vector3d mu_y = dst.rowwise().mean();
  const Eigen::Matrix3Xd xc = src.colwise() - mu_x;
  const Eigen::Matrix3Xd yc = dst.colwise() - mu_y;
  const double sigma_x = inv_n * xc.squaredNorm();
  const Eigen::Matrix3d cov = inv_n * yc * xc.transpose();
  // SVD, text between eqs. (38) and (39). A rank below m - 1 = 2 leaves the rotation
  // undetermined (all points on a line or in one place).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& d = svd.singularValues();
  const double tiny = std::numeric_limits<double>::epsilon() * std::max(1.0, d(0));
  int rank = 0;
  for (int i = 0; i < 3; ++i) {
    rank += d(i) > tiny ? 1 : 0;
  }
  if (rank < 2) {
    return core::Status::Error(
        "Umeyama alignment: degenerate point set (cross-covariance rank " + std::to_string(rank) +
        " < 2: the points are collinear or coincide), the alignment is undetermined");
  }
  // Eq. (43): S = diag(1, 1, -1) when the best orthogonal matrix would be a reflection.
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  Eigen::Vector3d s_diag(1.0, 1.0, 1.0);
  if (u.determinant() * v.determinant() < 0.0) {
    s_diag(2) = -1.0;
  }
  Similarity3 out;
  // Eq. (40): R = U S V^T.
  out.rotation = u * s_diag.asDiagonal() * v.transpose();
  if (with_scale) {
    if (!(sigma_x > 0.0)) {
      return core::Status::Error(
          "Umeyama alignment: all source points coincide, the scale is undetermined");
    }
    // Eq. (42): c = tr(D S) / sigma_x^2.
    out.scale = d.dot(s_diag) / sigma_x;
  }
  // Eq. (41): t = mu_y - c R mu_x.
  out.translation = mu_y - out.scale * (out.rotation * mu_x);
  return out;
}

core::Result<Similarity3> computeAlignment(const std::vector<core::Pose3>& gt,
                                           const std::vector<core::Pose3>& est, AlignmentMode mode,
                                           std::size_t first_n) {
  if (gt.size() != est.size()) {
    return core::Status::Error("alignment: " + std::to_string(gt.size()) + " ground-truth and " +
                               std::to_string(est.size()) + " estimated poses");
  }
  if (mode == AlignmentMode::kNone) {
    return Similarity3();
  }
  if (gt.empty()) {
    return core::Status::Error("alignment: no poses");
  }
  if (mode == AlignmentMode::kOrigin) {
    // T such that T * est[0] == gt[0]: T = gt[0] * est[0]^-1 (exactly the identity when
    // the two poses are equal, instead of the identity up to rounding).
    if (gt.front().translation() == est.front().translation() &&
        gt.front().rotation().coeffs() == est.front().rotation().coeffs()) {
      return Similarity3();
    }
    const core::Pose3 t = gt.front() * est.front().inverse();
    Similarity3 out;
    out.rotation = t.rotationMatrix();
    out.translation = t.translation();
    return out;
  }
  const std::size_t n = first_n == 0 ? gt.size() : std::min(first_n, gt.size());
  Eigen::Matrix3Xd src(3, static_cast<Eigen::Index>(n)), dst(3, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    src.col(static_cast<Eigen::Index>(i)) = est[i].translation();
    dst.col(static_cast<Eigen::Index>(i)) = gt[i].translation();
  }
  return umeyamaAlignment(src, dst, mode == AlignmentMode::kSim3);
}

}  // namespace omnimapper::eval
