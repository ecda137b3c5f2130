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
  if (max_inner_iterations < 1) return bad("max_inner_iterations must be >= 1");
  if (!(reuse_distance >= 0.0)) return bad("reuse_distance must be >= 0 m");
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
  // point_to_plane: the target's unit normal; zero where the target has no
  // plane (a voxel-map point whose voxel is not planar): point-to-point there.
  Eigen::Vector3d normal;
};

// What the residuals need besides the correspondences. Null members are
// not used by the method.
struct Problem {
  Method method = Method::kPointToPoint;
  const Points* source = nullptr;
  const std::vector<Eigen::Matrix3d>* source_cov = nullptr;
  const std::vector<Eigen::Matrix3d>* target_cov = nullptr;
  Kernel kernel = Kernel::kNone;
  double kernel_scale = 1.0;
  /// Sum the robust cost (only the LM step test reads it; log1p per point).
  bool want_cost = true;
  /// GICP: also sum Linearization::H_geometric (one 3x3 eigenvalue per point).
  bool want_geometric = false;
};

struct Linearization {
  Matrix6d H = Matrix6d::Zero();            // J^T W J
  Vector6d g = Vector6d::Zero();            // J^T W r
  Matrix6d H_geometric = Matrix6d::Zero();  // GICP: J^T (W - lambda_min(W) I) J, at the end
  double cost = 0.0;                        // sum of rho(e)
  double weighted_sq = 0.0;                 // sum of w e^2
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
// `weights` (GICP only): kStore fills it with each correspondence's W at T;
// kReuse uses the stored W instead, so the LM step test and the further
// steps at the same correspondences work under the same weights (and skip
// two 3x3 products and an inverse per point), as PCL's GICP does within one
// outer iteration.
enum class Weights { kCompute, kStore, kReuse };

// The distinct blocks of the symmetric 6x6 system H = [[vv, vw], [vw^T, ww]],
// g = (v, w) of the left perturbation q -> Exp(w) q + v, summed per point.
struct NormalBlocks {
  Eigen::Matrix3d Hvv = Eigen::Matrix3d::Zero(), Hvw = Eigen::Matrix3d::Zero(),
                  Hww = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gv = Eigen::Vector3d::Zero(), gw = Eigen::Vector3d::Zero();

  // J^T W J with J = [I, -[q]x] and a 3x3 weight W (GICP; g only when r is given):
  // [[W, -W[q]x], [[q]x W, -[q]x W [q]x]].
  void addWeighted(double w, const Eigen::Matrix3d& W, const Eigen::Vector3d& q) {
    const Eigen::Matrix3d WQ = W * core::hat(q);
    Hvv.noalias() += w * W;
    Hvw.noalias() -= w * WQ;
    Hww.noalias() -= w * core::hat(q) * WQ;
  }
  // J = [I, -[q]x]: J^T J = [[I, -[q]x], [[q]x, |q|^2 I - q q^T]], J^T r = (r, q x r).
  void addPointToPoint(double w, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
    Hvv.diagonal().array() += w;
    Hvw.noalias() -= w * core::hat(q);
    Hww.noalias() -= w * q * q.transpose();
    Hww.diagonal().array() += w * q.squaredNorm();
    gv.noalias() += w * r;
    gw.noalias() += w * q.cross(r);
  }
  // j = n^T [I, -[q]x] = (n, q x n) for the scalar residual rs = n . r.
  void addPointToPlane(double w, const Eigen::Vector3d& q, const Eigen::Vector3d& n, double rs) {
    const Eigen::Vector3d m = q.cross(n);
    Hvv.noalias() += (w * n) * n.transpose();
    Hvw.noalias() += (w * n) * m.transpose();
    Hww.noalias() += (w * m) * m.transpose();
    gv.noalias() += (w * rs) * n;
    gw.noalias() += (w * rs) * m;
  }
  Matrix6d H() const {
    Matrix6d h;
    h << Hvv, Hvw, Hvw.transpose(), Hww;
    return h;
  }
  Vector6d g() const {
    Vector6d out;
    out << gv, gw;
    return out;
  }
};

// To the right perturbation T (+) (v, w) = (R Exp(w), t + R v): to first
// order it is the left one with (v_l, w_l) = (R v + [t]x R w, R w), i.e.
// Ad = [[R, [t]x R], [0, R]], so H = Ad^T H_l Ad and g = Ad^T g_l.
Matrix6d leftToRightAdjoint(const Eigen::Isometry3d& T) {
  const Eigen::Matrix3d R = T.linear();
  Matrix6d Ad = Matrix6d::Zero();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.topRightCorner<3, 3>() = core::hat(T.translation()) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  return Ad;
}

Matrix6d symmetricRightH(const Matrix6d& Ad, const Matrix6d& H_left) {
  const Matrix6d H = Ad.transpose() * H_left * Ad;
  return 0.5 * (H + H.transpose());
}

// W - lambda_min(W) I: the part of a GICP weight above its isotropic floor,
// the geometric information fillCovariance judges observability on.
Eigen::Matrix3d aboveSmallestEigenvalue(const Eigen::Matrix3d& W) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ew;
  ew.computeDirect(W, Eigen::EigenvaluesOnly);
  Eigen::Matrix3d Wg = W;
  Wg.diagonal().array() -= ew.eigenvalues()(0);
  return Wg;
}

// GICP's W = (C_b + R C_a R^T)^-1 of one correspondence.
Eigen::Matrix3d gicpWeight(const Problem& P, const Eigen::Matrix3d& R, const Correspondence& c) {
  const Eigen::Matrix3d C =
      (*P.target_cov)[c.target] + R * (*P.source_cov)[c.source] * R.transpose();
  return C.inverse();
}

Linearization linearize(const Problem& P, const Eigen::Isometry3d& T,
                        const std::vector<Correspondence>& corr, bool jacobians,
                        std::vector<Eigen::Matrix3d>* weights = nullptr,
                        Weights mode = Weights::kCompute) {
  Linearization L;
  const Eigen::Matrix3d R = T.linear();
  const bool gicp = weights != nullptr && P.method == Method::kGicp;
  const bool store = gicp && mode == Weights::kStore;
  const bool reuse = gicp && mode == Weights::kReuse && weights->size() == corr.size();
  if (store) weights->resize(corr.size());
  // The sums are taken for the left perturbation q -> Exp(w) q + v of the
  // transformed point q = T a, whose Jacobian [I, -[q]x] needs neither R nor
  // a 3x6 product per point; the right-perturbation system is recovered once
  // at the end with the adjoint (J_right = J_left Ad, below). Only the three
  // distinct 3x3 blocks of the symmetric H are summed.
  NormalBlocks S;
  NormalBlocks G;  // H_geometric's blocks (g unused)
  const bool geometric = jacobians && P.want_geometric && P.method == Method::kGicp;
  // The IRLS weight of one residual of squared (Mahalanobis) norm e2 with
  // `dims` scalar components; adds its robust cost when asked.
  const bool none = P.kernel == Kernel::kNone;
  auto robust = [&](double e2, std::size_t dims) {
    L.weighted_sq += e2;  // corrected below for robust kernels
    L.residual_dims += dims;
    if (none) {
      L.cost += 0.5 * e2;
      return 1.0;
    }
    const double e = std::sqrt(e2);
    const double w = kernelWeight(P.kernel, e, P.kernel_scale);
    if (P.want_cost) L.cost += kernelCost(P.kernel, e, P.kernel_scale);
    L.weighted_sq += (w - 1.0) * e2;
    return w;
  };
  auto pointToPoint = [&](const Eigen::Vector3d& r, const Eigen::Vector3d& q) {
    const double w = robust(r.squaredNorm(), 3);
    if (jacobians) S.addPointToPoint(w, q, r);
  };
  std::size_t k = 0;
  for (const Correspondence& c : corr) {
    const std::size_t slot = k++;
    const Eigen::Vector3d q = T * (*P.source)[c.source];
    const Eigen::Vector3d r = q - c.point;
    switch (P.method) {
      case Method::kPointToPoint:
        pointToPoint(r, q);
        break;
      case Method::kPointToPlane: {
        const Eigen::Vector3d& n = c.normal;
        if (n.isZero()) {
          pointToPoint(r, q);
          break;
        }
        const double rs = n.dot(r);
        const double w = robust(rs * rs, 1);
        if (jacobians) S.addPointToPlane(w, q, n, rs);
        break;
      }
      case Method::kGicp: {
        const Eigen::Matrix3d W = reuse ? (*weights)[slot] : gicpWeight(P, R, c);
        if (store) (*weights)[slot] = W;
        const Eigen::Vector3d Wr = W * r;
        const double w = robust(std::max(0.0, r.dot(Wr)), 3);
        if (jacobians) {
          S.addWeighted(w, W, q);
          S.gv.noalias() += w * Wr;
          S.gw.noalias() += w * q.cross(Wr);
        }
        if (geometric) G.addWeighted(w, aboveSmallestEigenvalue(W), q);
        break;
      }
    }
  }
  if (jacobians) {
    const Matrix6d Ad = leftToRightAdjoint(T);
    L.H = symmetricRightH(Ad, S.H());
    L.g.noalias() = Ad.transpose() * S.g();
    if (geometric) L.H_geometric = symmetricRightH(Ad, G.H());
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
  Eigen::Vector3d normal;
  for (std::size_t i = 0; i < source.size(); ++i) {
    if (search(T * source[i], max_sq, &index, &point, &normal)) {
      out->push_back(
          {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(index), point, normal});
    }
  }
}

double farthestNorm(const Points& points) {
  double r = 0.0;
  for (const Eigen::Vector3d& p : points) r = std::max(r, p.norm());
  return r;
}

// Inliers, fitness (their share of the source) and their RMSE at T.
void fillFitQuality(const Points& source, const Eigen::Isometry3d& T,
                    const std::vector<Correspondence>& corr, RegistrationResult* res) {
  res->num_inliers = corr.size();
  res->fitness = source.empty() ? 0.0 : static_cast<double>(corr.size()) / source.size();
  double sq = 0.0;
  for (const Correspondence& c : corr) sq += (T * source[c.source] - c.point).squaredNorm();
  res->rmse = corr.empty() ? 0.0 : std::sqrt(sq / static_cast<double>(corr.size()));
}

// One Levenberg-Marquardt step at fixed correspondences (and GICP weights):
// up to ten dampings, each kept only if it lowers the cost L.cost at T.
// Returns whether one was kept (then T moved, lambda shrank); `d` is the last step tried.
bool levenbergMarquardtStep(const Problem& P, const std::vector<Correspondence>& corr,
                            const Linearization& L, const RegistrationOptions& o,
                            std::vector<Eigen::Matrix3d>* weights, double* lambda,
                            Eigen::Isometry3d* T, Vector6d* d) {
  if (*lambda < 0.0) *lambda = o.lm_initial_lambda * L.H.diagonal().mean();
  for (int attempt = 0; attempt < 10; ++attempt) {
    *d = solveObservable(L.H, L.g, *lambda, o.degenerate_eigen_ratio);
    const Eigen::Isometry3d candidate = retract(*T, *d);
    if (linearize(P, candidate, corr, false, weights, Weights::kReuse).cost <= L.cost) {
      *T = candidate;
      *lambda = std::max(*lambda / 10.0, 1e-12);
      return true;
    }
    *lambda *= 10.0;
  }
  return false;
}

// Covariance: the Gauss-Newton approximation sigma^2 (J^T W J)^-1, with the
// residual variance of unit weight estimated from the fit (Bjorck,
// "Numerical methods for least squares problems", 1996, Sec. 1.1.4), and
// unobservable directions set to degenerate_variance. Which directions are
// observable is judged on G, the geometric information: for GICP the part of
// each W above its smallest eigenvalue. A plane-shaped covariance
// (1, 1, epsilon) gives W an in-plane floor of about 1/2 that any two clouds
// share, so a flat floor's J^T W J is well conditioned (x, y, yaw "seen" with
// sub-millimetre sigmas) although nothing in the geometry fixes them; without
// that floor they have no information, as for point-to-plane.
void fillCovariance(const Linearization& L, const Matrix6d& G, const RegistrationOptions& o,
                    RegistrationResult* res) {
  const double sigma2 =
      L.residual_dims > 6 ? L.weighted_sq / static_cast<double>(L.residual_dims - 6) : 1.0;
  Eigen::SelfAdjointEigenSolver<Matrix6d> eg(G);
  const double threshold = std::max(eg.eigenvalues()(5), 0.0) * o.degenerate_eigen_ratio;
  std::vector<int> observable;
  for (int i = 0; i < 6; ++i) {
    if (eg.eigenvalues()(i) > threshold && eg.eigenvalues()(i) > 0.0) observable.push_back(i);
  }
  res->degenerate_directions = 6 - static_cast<int>(observable.size());
  // sigma^2 (U^T H U)^-1 on the observable subspace U, degenerate_variance
  // on its complement.
  Eigen::MatrixXd U(6, observable.size());
  for (std::size_t k = 0; k < observable.size(); ++k)
    U.col(k) = eg.eigenvectors().col(observable[k]);
  res->covariance = o.degenerate_variance * (Matrix6d::Identity() - U * U.transpose());
  if (!observable.empty()) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(U.transpose() * L.H * U);
    Eigen::VectorXd var(observable.size());
    for (Eigen::Index i = 0; i < var.size(); ++i) {
      const double e = es.eigenvalues()(i);
      var(i) = e > 0.0 ? std::min(std::max(sigma2, 1e-12) / e, o.degenerate_variance)
                       : o.degenerate_variance;
    }
    const Eigen::MatrixXd V = U * es.eigenvectors();
    res->covariance += V * var.asDiagonal() * V.transpose();
  }
  res->covariance = 0.5 * (res->covariance + res->covariance.transpose());
}

// The Gauss-Newton / Levenberg-Marquardt loop shared by every method, with
// the nearest-neighbour search as the only difference between a k-d tree
// target and a voxel-hash map. LM follows Madsen, Nielsen, Tingleff,
// "Methods for non-linear least squares problems" (IMM 2004), Sec. 3.2:
// a step is kept only if it lowers the cost at fixed correspondences.
template <class Search>
RegistrationResult solve(Problem P, const Search& search, const Eigen::Isometry3d& init,
                         const RegistrationOptions& o) {
  P.want_cost = o.solver == Solver::kLevenbergMarquardt;
  RegistrationResult res;
  const Points& source = *P.source;
  res.num_source = source.size();
  // Bounds how far a step (v, w) moves any source point: |v| + |w| * radius.
  const double source_radius = farthestNorm(source);
  const double max_sq = o.max_correspondence_distance * o.max_correspondence_distance;
  Eigen::Isometry3d T = init;
  std::vector<Correspondence> corr;
  corr.reserve(source.size());
  std::vector<Eigen::Matrix3d> weights;  // GICP's W of the current correspondences
  const auto small = [&o](const Vector6d& d) {
    return d.head<3>().norm() < o.translation_epsilon && d.tail<3>().norm() < o.rotation_epsilon;
  };
  // With kernel_warmup, a first phase without the kernel (one update per
  // search) brings the pose into the kernel's basin, then the kernel phase
  // refines it. Both share the max_iterations budget.
  const Kernel kernel = P.kernel;
  const bool warmup = o.kernel_warmup && kernel != Kernel::kNone;
  bool starved = false;  // too few correspondences: give up
  for (int phase = warmup ? 0 : 1; phase < 2 && !starved; ++phase) {
    P.kernel = phase == 0 ? Kernel::kNone : kernel;
    const int max_inner = phase == 0 ? 1 : o.max_inner_iterations;
    double lambda = -1.0;  // LM damping; set from H on the phase's first iteration
    res.converged = false;
    while (res.iterations < o.max_iterations) {
      ++res.iterations;
      findCorrespondences(search, source, T, max_sq, &corr);
      if (corr.size() < 6) {  // nothing to register against: not converged
        starved = true;
        break;
      }
      // Up to max_inner_iterations updates at these correspondences (and, for
      // GICP, the weights W of this search): the search and the 3x3 inverses
      // are most of an iteration's cost, and while the steps stay small the
      // nearest neighbours would barely change.
      bool first_step_small = false;
      for (int inner = 0; inner < max_inner; ++inner) {
        const Linearization L =
            linearize(P, T, corr, true, &weights, inner == 0 ? Weights::kStore : Weights::kReuse);
        ++res.updates;
        Vector6d d;
        bool accepted = true;
        if (o.solver == Solver::kGaussNewton) {
          d = solveObservable(L.H, L.g, 0.0, o.degenerate_eigen_ratio);
          T = retract(T, d);
        } else {
          accepted = levenbergMarquardtStep(P, corr, L, o, &weights, &lambda, &T, &d);
        }
        // No step lowers the cost at these correspondences, or the step is
        // within the epsilons: a (local) minimum for this correspondence set.
        const bool done = !accepted || small(d);
        if (inner == 0) first_step_small = done;
        if (done) break;
        // A step that moves the source by more than reuse_distance may change
        // the nearest neighbours: search again.
        if (d.head<3>().norm() + d.tail<3>().norm() * source_radius > o.reuse_distance) break;
      }
      // The new correspondences did not move the pose: converged.
      if (first_step_small) {
        res.converged = true;
        break;
      }
    }
  }
  P.kernel = kernel;
  T.linear() = core::expQuaternion(core::logQuaternion(Eigen::Quaterniond(T.linear())))
                   .toRotationMatrix();  // re-orthonormalise after many products
  res.T_target_source = T;

  // Quality at the final pose. A converged run's last search was made within
  // the epsilons of it, so its correspondences are reused (one search less,
  // ~1/6 of the run); otherwise search again.
  if (!res.converged) findCorrespondences(search, source, T, max_sq, &corr);
  fillFitQuality(source, T, corr, &res);
  P.want_geometric = true;
  const Linearization L = linearize(P, T, corr, true);
  res.information = L.H;
  fillCovariance(L, P.method == Method::kGicp ? L.H_geometric : L.H, o, &res);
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
  const bool with_normals = options.method == Method::kPointToPlane;
  if (with_normals && target.normals().size() != target.size()) {
    return Status::Error("registration: point_to_plane needs a target prepared with normals");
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
                    Eigen::Vector3d* point, Eigen::Vector3d* normal) {
    double d2 = 0.0;
    if (!tree.nearest(q, max_sq, index, &d2)) return false;
    *point = tp[*index];
    *normal = with_normals ? target.normals()[*index] : Eigen::Vector3d::Zero();
    return true;
  };
  return solve(P, search, T_target_source_init, options);
}

Result<RegistrationResult> alignToMap(const VoxelHashMap& map, const Points& source,
                                      const Eigen::Isometry3d& T_map_source_init,
                                      const RegistrationOptions& options, std::size_t min_points) {
  if (Status s = options.validate(); !s) return s;
  if (options.method == Method::kGicp) {
    return Status::Error(
        "registration: alignToMap supports point_to_point and point_to_plane, not gicp");
  }
  const bool with_normals = options.method == Method::kPointToPlane;
  if (with_normals && !map.options().normals) {
    return Status::Error(
        "registration: point_to_plane against a voxel map needs VoxelHashMapOptions::normals");
  }
  if (map.empty()) return Status::Error("registration: the voxel map is empty");
  std::size_t dropped = 0;
  const Points finite = finitePoints(source, &dropped);
  if (Status s = checkCloud(finite, std::max<std::size_t>(min_points, 1), "source", dropped); !s) {
    return s;
  }
  Problem P;
  P.method = options.method;
  P.source = &finite;
  P.kernel = options.kernel;
  P.kernel_scale = options.kernel_scale;
  auto search = [&map, with_normals](const Eigen::Vector3d& q, double max_sq, std::size_t* index,
                                     Eigen::Vector3d* point, Eigen::Vector3d* normal) {
    double d2 = 0.0;
    *index = 0;
    normal->setZero();
    return map.nearest(q, max_sq, point, &d2, with_normals ? normal : nullptr);
  };
  return solve(P, search, T_map_source_init, options);
}

}  // namespace omnimapper::registration
