#include "omnimapper/registration/registration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/core/math/so3.h"
#include "omnimapper/registration/local_geometry.h"

namespace omnimapper::registration {

using core::Result;
using core::Status;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix36d = Eigen::Matrix<double, 3, 6>;

namespace {
constexpr core::EnumName<Method> kMethodNames[] = {{Method::kGicp, "gicp"},
                                                   {Method::kPointToPlane, "point_to_plane"},
                                                   {Method::kPointToPoint, "point_to_point"}};
}  // namespace

const char* toString(Method method) { return core::enumName(kMethodNames, method); }

Result<Method> parseMethod(const std::string& text) {
  return core::parseEnum(kMethodNames, text, "registration method");
}

Status PrepareOptions::validate() const {
  if (num_neighbors < 3) {
    return Status::Error("registration: num_neighbors must be >= 3, got " +
                         std::to_string(num_neighbors));
  }
  if (!(covariance_epsilon > 0.0 && covariance_epsilon < 1.0)) {
    return Status::Error("registration: covariance_epsilon must be in (0, 1), got " +
                         std::to_string(covariance_epsilon));
  }
  if (min_points < 1) return Status::Error("registration: min_points must be >= 1");
  return Status::Ok();
}

PrepareOptions PrepareOptions::forMethod(Method method) {
  PrepareOptions o;
  o.normals = method == Method::kPointToPlane;
  o.covariances = method == Method::kGicp;
  return o;
}

Result<PreparedCloud> PreparedCloud::create(Points points, const PrepareOptions& options,
                                            const std::string& what) {
  if (Status s = options.validate(); !s) return s;
  PreparedCloud c;
  c.points_ = finitePoints(points, &c.dropped_nan_);
  if (Status s = checkCloud(c.points_, options.min_points, what, c.dropped_nan_); !s) return s;
  c.tree_ = std::make_unique<KdTree>(c.points_);
  if (options.normals || options.covariances) {
    LocalGeometry g = estimateLocalGeometry(c.points_, *c.tree_, options.num_neighbors,
                                            options.covariance_epsilon);
    if (options.normals) c.normals_ = std::move(g.normals);
    if (options.covariances) c.covariances_ = std::move(g.covariances);
  }
  return c;
}

Status RegistrationOptions::validate() const {
  auto bad = [](const std::string& what) { return Status::Error("registration: " + what); };
  if (!(max_correspondence_distance > 0.0) || !std::isfinite(max_correspondence_distance)) {
    return bad("max_correspondence_distance must be > 0 m, got " +
               std::to_string(max_correspondence_distance));
  }
  if (max_iterations < 1) return bad("max_iterations must be >= 1");
  if (!(kernel_scale > 0.0) || !std::isfinite(kernel_scale)) {
    return bad("kernel_scale must be > 0, got " + std::to_string(kernel_scale));
  }
  if (!(translation_epsilon >= 0.0) || !(rotation_epsilon >= 0.0)) {
    return bad("translation_epsilon and rotation_epsilon must be >= 0");
  }
  if (!(lm_initial_lambda > 0.0)) return bad("lm_initial_lambda must be > 0");
  if (!(degenerate_eigen_ratio > 0.0 && degenerate_eigen_ratio < 1.0)) {
    return bad("degenerate_eigen_ratio must be in (0, 1)");
  }
  if (!(degenerate_variance > 0.0)) return bad("degenerate_variance must be > 0");
  return Status::Ok();
}

namespace {

struct Correspondence {
  std::uint32_t source;
  std::uint32_t target;   // index into the target cloud (unused for the voxel map)
  Eigen::Vector3d point;  // the target point
};

// What the residuals need besides the correspondences. Null members are
// not used by the method.
struct Problem {
  Method method = Method::kPointToPoint;
  const Points* source = nullptr;
  const std::vector<Eigen::Matrix3d>* source_cov = nullptr;
  const std::vector<Eigen::Vector3d>* target_normals = nullptr;
  const std::vector<Eigen::Matrix3d>* target_cov = nullptr;
  Kernel kernel = Kernel::kNone;
  double kernel_scale = 1.0;
};

struct Linearization {
  Matrix6d H = Matrix6d::Zero();  // J^T W J
  Vector6d g = Vector6d::Zero();  // J^T W r
  double cost = 0.0;              // sum of rho(e)
  double weighted_sq = 0.0;       // sum of w e^2
  std::size_t residual_dims = 0;
};

// One pass over the correspondences at pose T. The Jacobian is that of
// r(T (+) d) = R Exp(w) a + t + R v - b at d = 0:  dr/dv = R, dr/dw = -R [a]x.
// For GICP, W = (C_b + R C_a R^T)^-1 (Segal et al. 2009, Sec. III, eq. 2:
// T* = argmin sum d_i^T (C_i^B + T C_i^A T^T)^-1 d_i with d_i = b_i - T a_i,
// the maximum-likelihood objective) is held fixed within a pass: W is not
// differentiated, as in the paper's own and most later implementations.
// Point-to-plane uses the scalar n_b . (T a - b) (Chen & Medioni 1992;
// linearised as in Low, "Linear least-squares optimization for point-to-plane
// ICP", TR04-004, 2004, but iterated on SE(3) here). Robust kernels enter as
// IRLS weights on the residual's (Mahalanobis) norm.
//
// `weights` (GICP only): with jacobians, filled with each correspondence's W;
// without, when non-empty, those W are reused, so the LM step test compares
// costs under the same weights (and skips 3x3 products and an inverse per
// point).
Linearization linearize(const Problem& P, const Eigen::Isometry3d& T,
                        const std::vector<Correspondence>& corr, bool jacobians,
                        std::vector<Eigen::Matrix3d>* weights = nullptr) {
  Linearization L;
  const Eigen::Matrix3d R = T.linear();
  const bool store = jacobians && weights != nullptr && P.method == Method::kGicp;
  const bool reuse = !jacobians && weights != nullptr && weights->size() == corr.size() &&
                     P.method == Method::kGicp;
  if (store) weights->resize(corr.size());
  // The IRLS weight of one residual of squared (Mahalanobis) norm e2 with
  // `dims` scalar components; adds its robust cost.
  auto robust = [&](double e2, std::size_t dims) {
    const double e = std::sqrt(e2);
    const double w = kernelWeight(P.kernel, e, P.kernel_scale);
    L.cost += kernelCost(P.kernel, e, P.kernel_scale);
    L.weighted_sq += w * e2;
    L.residual_dims += dims;
    return w;
  };
  std::size_t k = 0;
  for (const Correspondence& c : corr) {
    const std::size_t slot = k++;
    const Eigen::Vector3d& a = (*P.source)[c.source];
    const Eigen::Vector3d r = T * a - c.point;
    Matrix36d J;
    if (jacobians) {
      J.leftCols<3>() = R;
      J.rightCols<3>() = -R * core::hat(a);
    }
    switch (P.method) {
      case Method::kPointToPoint: {
        const double w = robust(r.squaredNorm(), 3);
        if (jacobians) {
          L.H.noalias() += w * J.transpose() * J;
          L.g.noalias() += w * J.transpose() * r;
        }
        break;
      }
      case Method::kPointToPlane: {
        const Eigen::Vector3d& n = (*P.target_normals)[c.target];
        const double rs = n.dot(r);
        const double w = robust(rs * rs, 1);
        if (jacobians) {
          const Eigen::Matrix<double, 1, 6> j = n.transpose() * J;
          L.H.noalias() += w * j.transpose() * j;
          L.g.noalias() += (w * rs) * j.transpose();
        }
        break;
      }
      case Method::kGicp: {
        Eigen::Matrix3d W;
        if (reuse) {
          W = (*weights)[slot];
        } else {
          const Eigen::Matrix3d C =
              (*P.target_cov)[c.target] + R * (*P.source_cov)[c.source] * R.transpose();
          W = C.inverse();
          if (store) (*weights)[slot] = W;
        }
        const Eigen::Vector3d Wr = W * r;
        const double w = robust(std::max(0.0, r.dot(Wr)), 3);
        if (jacobians) {
          const Matrix36d WJ = W * J;
          L.H.noalias() += w * J.transpose() * WJ;
          L.g.noalias() += w * J.transpose() * Wr;
        }
        break;
      }
    }
  }
  return L;
}

// T (+) d = (R Exp(w), t + R v), core::Pose3::retract's convention.
Eigen::Isometry3d retract(const Eigen::Isometry3d& T, const Vector6d& d) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.linear() = T.linear() * core::expQuaternion(d.tail<3>()).toRotationMatrix();
  out.translation() = T.translation() + T.linear() * d.head<3>();
  return out;
}

// Solves (H + lambda I) d = -g in the observable subspace only: eigen
// directions of H below ratio * (largest eigenvalue) get no update, so a
// flat floor or a corridor cannot send the pose along its null space (the
// "solution remapping" idea of Zhang, Kaess, Singh, "On degeneracy of
// optimization-based state estimation problems", ICRA 2016).
Vector6d solveObservable(const Matrix6d& H, const Vector6d& g, double lambda, double ratio) {
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(H);
  const Vector6d& ev = es.eigenvalues();  // ascending
  const double threshold = std::max(ev(5), 0.0) * ratio;
  Vector6d d = Vector6d::Zero();
  for (int i = 0; i < 6; ++i) {
    if (!(ev(i) > threshold) || !(ev(i) > 0.0)) continue;
    const Vector6d v = es.eigenvectors().col(i);
    d -= v * (v.dot(g) / (ev(i) + lambda));
  }
  return d;
}

template <class Search>
void findCorrespondences(const Search& search, const Points& source, const Eigen::Isometry3d& T,
                         double max_sq, std::vector<Correspondence>* out) {
  out->clear();
  std::size_t index = 0;
  Eigen::Vector3d point;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (search(T * source[i], max_sq, &index, &point)) {
      out->push_back({static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(index), point});
    }
  }
}

// The Gauss-Newton / Levenberg-Marquardt loop shared by every method, with
// the nearest-neighbour search as the only difference between a k-d tree
// target and a voxel-hash map. LM follows Madsen, Nielsen, Tingleff,
// "Methods for non-linear least squares problems" (IMM 2004), Sec. 3.2:
// a step is kept only if it lowers the cost at fixed correspondences.
template <class Search>
RegistrationResult solve(const Problem& P, const Search& search, const Eigen::Isometry3d& init,
                         const RegistrationOptions& o) {
  RegistrationResult res;
  const Points& source = *P.source;
  res.num_source = source.size();
  const double max_sq = o.max_correspondence_distance * o.max_correspondence_distance;
  Eigen::Isometry3d T = init;
  std::vector<Correspondence> corr;
  corr.reserve(source.size());
  std::vector<Eigen::Matrix3d> weights;  // GICP's W of the current linearisation
  double lambda = -1.0;                  // LM damping; set from H on the first iteration
  for (int iter = 1; iter <= o.max_iterations; ++iter) {
    findCorrespondences(search, source, T, max_sq, &corr);
    res.iterations = iter;
    if (corr.size() < 6) break;  // nothing to register against: not converged
    const Linearization L = linearize(P, T, corr, true, &weights);
    Vector6d d;
    bool accepted = true;
    if (o.solver == Solver::kGaussNewton) {
      d = solveObservable(L.H, L.g, 0.0, o.degenerate_eigen_ratio);
      T = retract(T, d);
    } else {
      if (lambda < 0.0) lambda = o.lm_initial_lambda * L.H.diagonal().mean();
      accepted = false;
      for (int attempt = 0; attempt < 10 && !accepted; ++attempt) {
        d = solveObservable(L.H, L.g, lambda, o.degenerate_eigen_ratio);
        const Eigen::Isometry3d candidate = retract(T, d);
        if (linearize(P, candidate, corr, false, &weights).cost <= L.cost) {
          T = candidate;
          lambda = std::max(lambda / 10.0, 1e-12);
          accepted = true;
        } else {
          lambda *= 10.0;
        }
      }
    }
    // No step lowers the cost at these correspondences: a (local) minimum.
    if (!accepted ||
        (d.head<3>().norm() < o.translation_epsilon && d.tail<3>().norm() < o.rotation_epsilon)) {
      res.converged = true;
      break;
    }
  }
  T.linear() = core::expQuaternion(core::logQuaternion(Eigen::Quaterniond(T.linear())))
                   .toRotationMatrix();  // re-orthonormalise after many products
  res.T_target_source = T;

  // Quality at the final pose. A converged run's last search was made within
  // the epsilons of it, so its correspondences are reused (one search less,
  // ~1/6 of the run); otherwise search again.
  if (!res.converged) findCorrespondences(search, source, T, max_sq, &corr);
  res.num_inliers = corr.size();
  res.fitness = source.empty() ? 0.0 : static_cast<double>(corr.size()) / source.size();
  double sq = 0.0;
  for (const Correspondence& c : corr) sq += (T * source[c.source] - c.point).squaredNorm();
  res.rmse = corr.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(corr.size()));
  const Linearization L = linearize(P, T, corr, true);
  res.information = L.H;
  // Covariance: the Gauss-Newton approximation sigma^2 (J^T W J)^-1, with the
  // residual variance of unit weight estimated from the fit (Bjorck,
  // "Numerical methods for least squares problems", 1996, Sec. 1.1.4), and
  // unobservable directions set to degenerate_variance.
  const double sigma2 =
      L.residual_dims > 6 ? L.weighted_sq / static_cast<double>(L.residual_dims - 6) : 1.0;
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(L.H);
  const Vector6d& ev = es.eigenvalues();
  const double threshold = std::max(ev(5), 0.0) * o.degenerate_eigen_ratio;
  Vector6d var;
  res.degenerate_directions = 0;
  for (int i = 0; i < 6; ++i) {
    if (ev(i) > threshold && ev(i) > 0.0) {
      var(i) = std::min(std::max(sigma2, 1e-12) / ev(i), o.degenerate_variance);
    } else {
      var(i) = o.degenerate_variance;
      ++res.degenerate_directions;
    }
  }
  res.covariance = es.eigenvectors() * var.asDiagonal() * es.eigenvectors().transpose();
  return res;
}

}  // namespace

Result<RegistrationResult> align(const PreparedCloud& target, const PreparedCloud& source,
                                 const Eigen::Isometry3d& T_target_source_init,
                                 const RegistrationOptions& options) {
  if (Status s = options.validate(); !s) return s;
  if (!T_target_source_init.matrix().allFinite()) {
    return Status::Error("registration: the initial transform is not finite");
  }
  Problem P;
  P.method = options.method;
  P.source = &source.points();
  P.kernel = options.kernel;
  P.kernel_scale = options.kernel_scale;
  if (options.method == Method::kPointToPlane) {
    if (target.normals().size() != target.size()) {
      return Status::Error("registration: point_to_plane needs a target prepared with normals");
    }
    P.target_normals = &target.normals();
  }
  if (options.method == Method::kGicp) {
    if (target.covariances().size() != target.size() ||
        source.covariances().size() != source.size()) {
      return Status::Error("registration: gicp needs source and target prepared with covariances");
    }
    P.source_cov = &source.covariances();
    P.target_cov = &target.covariances();
  }
  const Points& tp = target.points();
  const KdTree& tree = target.tree();
  auto search = [&](const Eigen::Vector3d& q, double max_sq, std::size_t* index,
                    Eigen::Vector3d* point) {
    double d2 = 0.0;
    if (!tree.nearest(q, max_sq, index, &d2)) return false;
    *point = tp[*index];
    return true;
  };
  return solve(P, search, T_target_source_init, options);
}

Result<RegistrationResult> alignToMap(const VoxelHashMap& map, const Points& source,
                                      const Eigen::Isometry3d& T_map_source_init,
                                      const RegistrationOptions& options, std::size_t min_points) {
  if (Status s = options.validate(); !s) return s;
  if (options.method != Method::kPointToPoint) {
    return Status::Error("registration: alignToMap supports point_to_point only, not " +
                         std::string(toString(options.method)));
  }
  if (map.empty()) return Status::Error("registration: the voxel map is empty");
  std::size_t dropped = 0;
  const Points finite = finitePoints(source, &dropped);
  if (Status s = checkCloud(finite, std::max<std::size_t>(min_points, 1), "source", dropped); !s) {
    return s;
  }
  Problem P;
  P.method = Method::kPointToPoint;
  P.source = &finite;
  P.kernel = options.kernel;
  P.kernel_scale = options.kernel_scale;
  auto search = [&map](const Eigen::Vector3d& q, double max_sq, std::size_t* index,
                       Eigen::Vector3d* point) {
    double d2 = 0.0;
    *index = 0;
    return map.nearest(q, max_sq, point, &d2);
  };
  return solve(P, search, T_map_source_init, options);
}

}  // namespace omnimapper::registration
