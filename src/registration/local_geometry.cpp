#include "omnimapper/registration/local_geometry.h"

#include <Eigen/Eigenvalues>
#include <algorithm>

namespace omnimapper::registration {

LocalGeometry estimateLocalGeometry(const Points& points, const KdTree& tree, std::size_t k,
                                    double epsilon) {
  LocalGeometry g;
  const std::size_t n = points.size();
  g.normals.assign(n, Eigen::Vector3d::UnitZ());
  g.covariances.assign(n, Eigen::Matrix3d::Identity());
  k = std::max<std::size_t>(3, std::min(k, n));
  std::vector<std::size_t> idx;
  std::vector<double> d2;
  const Eigen::Vector3d plane_shape(epsilon, 1.0, 1.0);  // ascending, as the eigen solver sorts
  for (std::size_t i = 0; i < n; ++i) {
    tree.knn(points[i], k, &idx, &d2);
    if (idx.size() < 3) continue;
    // Sample covariance of the neighbourhood (one pass: sum and sum of outer
    // products; the neighbourhood is small and local, so cancellation is not
    // an issue at lidar ranges).
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
    for (std::size_t j : idx) {
      const Eigen::Vector3d& p = points[j];
      sum += p;
      sum_sq.noalias() += p * p.transpose();
    }
    const double m = static_cast<double>(idx.size());
    const Eigen::Vector3d mean = sum / m;
    const Eigen::Matrix3d cov = sum_sq / m - mean * mean.transpose();
    if (!(cov.trace() > 1e-12)) continue;  // coincident points: keep the isotropic default
    // Segal et al. 2009, Sec. III (plane-to-plane): replace the eigenvalues by (epsilon, 1, 1)
    // so every point is modelled as a small piece of plane; the surface
    // normal is the eigenvector of the smallest eigenvalue.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    const Eigen::Matrix3d& V = es.eigenvectors();
    g.covariances[i] = V * plane_shape.asDiagonal() * V.transpose();
    Eigen::Vector3d normal = V.col(0);
    if (normal.dot(points[i]) > 0.0) normal = -normal;  // face the sensor at the origin
    g.normals[i] = normal.normalized();
  }
  return g;
}

}  // namespace omnimapper::registration
