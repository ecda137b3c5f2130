#include "omnimapper/core/graph/between_factor.h"

#include "pose_factor_math.h"

namespace omnimapper::core {

using detail::PoseKind;
using detail::RowMat;

template <typename PoseT>
BetweenPoseFactor<PoseT>::BetweenPoseFactor(Key i, Key j, const PoseT& z, NoiseModel noise,
                                            RobustKernel kernel)
    : Factor({i, j}, {PoseKind<PoseT>::pose(), PoseKind<PoseT>::pose()}, std::move(noise), kernel),
      z_(z),
      z_inv_(z.inverse()) {
  checkResidualDim(detail::factorName<PoseT>("BetweenPose", "Factor").c_str(),
                   residualDim() == PoseT::kTangentDim, residualDim(), PoseT::kTangentDim);
}

template <typename PoseT>
std::string BetweenPoseFactor<PoseT>::typeName() const {
  return detail::factorName<PoseT>("BetweenPose");
}

namespace {

// Error E = A B with A = z^-1 and B = T_i^-1 T_j (g2o's EdgeSE2::computeError).
// Jacobians on the right-multiplied decoupled increment T (+) d = T (R(d_th), d_t):
//  * perturbing T_j: E' = E d, so dt_E/dd_t = R_E and dth_E/dd_th = 1;
//  * perturbing T_i: E' = (A d^-1 A^-1) E; to first order the conjugated increment has
//    rotation -d_th and translation -R_A d_t + d_th J t_A (J the 90-degree rotation), so
//    dt_E/dd_t = -R_A, dt_E/dd_th = J (t_A - t_E), dth_E/dd_th = -1.
bool betweenError(const Pose2& z_inv, const double* const* x, double* error,
                  double* const* jacobians) {
  const Pose2 ti = Pose2::fromArray(x[0]);
  const Pose2 tj = Pose2::fromArray(x[1]);
  const Pose2 e = z_inv * ti.between(tj);
  error[0] = e.x();
  error[1] = e.y();
  error[2] = e.theta();  // already wrapped to (-pi, pi]
  if (jacobians == nullptr) return true;
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat<3, 3>> J(jacobians[0]);
    const Eigen::Matrix2d ra = z_inv.rotationMatrix();
    const Eigen::Vector2d d = z_inv.translation() - e.translation();
    J.setZero();
    J.topLeftCorner<2, 2>() = -ra;
    J(0, 2) = -d.y();
    J(1, 2) = d.x();
    J(2, 2) = -1.0;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat<3, 3>> J(jacobians[1]);
    J.setZero();
    J.topLeftCorner<2, 2>() = e.rotationMatrix();
    J(2, 2) = 1.0;
  }
  return true;
}

// Error E = A B, A = z^-1, B = T_i^-1 T_j; e = (t_E, vec(q_E)) with q_E.w >= 0 as in g2o's
// EdgeSE3 (toVectorMQT). With q = (w, v) the sign-fixed error quaternion:
//  * perturbing T_j: E' = E (Exp(d_phi), d_rho): dt/dd_rho = R_E, and
//    vec(q (x) (1, d_phi/2)) = v + 0.5 (w I + [v]x) d_phi;
//  * perturbing T_i: E' = (A d^-1 A^-1) E whose first-order rotation is
//    alpha = -R_A d_phi and translation -R_A d_rho - [t_A]x R_A d_phi, so
//    dt/dd_rho = -R_A, dt/dd_phi = ([t_E]x - [t_A]x) R_A and
//    vec((1, alpha/2) (x) q) = v + 0.5 (w I - [v]x) alpha.
bool betweenError(const Pose3& z_inv, const double* const* x, double* error,
                  double* const* jacobians) {
  const Eigen::Map<const Eigen::Vector3d> ti_t(x[0]);
  const Eigen::Map<const Eigen::Quaterniond> ti_q(x[0] + 3);
  const Eigen::Map<const Eigen::Vector3d> tj_t(x[1]);
  const Eigen::Map<const Eigen::Quaterniond> tj_q(x[1] + 3);
  // B = T_i^-1 T_j, then E = A B (quaternions are unit: the manifold keeps them so).
  const Eigen::Quaterniond qi_inv = ti_q.conjugate();
  const Eigen::Quaterniond qb = qi_inv * tj_q;
  const Eigen::Vector3d tb = qi_inv * (tj_t - ti_t);
  const Eigen::Quaterniond& qa = z_inv.rotation();
  Eigen::Quaterniond qe = qa * qb;
  const Eigen::Vector3d te = z_inv.translation() + qa * tb;
  if (qe.w() < 0.0) qe.coeffs() = -qe.coeffs();
  Eigen::Map<Eigen::Vector3d>{error} = te;
  Eigen::Map<Eigen::Vector3d>{error + 3} = qe.vec();
  if (jacobians == nullptr) return true;
  const double w = qe.w();
  const Eigen::Vector3d v = qe.vec();
  if (jacobians[0] != nullptr) {
    Eigen::Map<RowMat<6, 6>> J(jacobians[0]);
    const Eigen::Matrix3d ra = qa.toRotationMatrix();
    J.setZero();
    J.topLeftCorner<3, 3>() = -ra;
    J.topRightCorner<3, 3>() = (hat(te) - hat(z_inv.translation())) * ra;
    J.bottomRightCorner<3, 3>() = -0.5 * (w * Eigen::Matrix3d::Identity() - hat(v)) * ra;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowMat<6, 6>> J(jacobians[1]);
    J.setZero();
    J.topLeftCorner<3, 3>() = qe.toRotationMatrix();
    J.bottomRightCorner<3, 3>() = 0.5 * (w * Eigen::Matrix3d::Identity() + hat(v));
  }
  return true;
}

}  // namespace

template <typename PoseT>
bool BetweenPoseFactor<PoseT>::evaluateError(const double* const* x, double* error,
                                             double* const* jacobians) const {
  return betweenError(z_inv_, x, error, jacobians);
}

template class BetweenPoseFactor<Pose2>;
template class BetweenPoseFactor<Pose3>;

BetweenVectorFactor::BetweenVectorFactor(Key i, Key j, VariableType type, Eigen::VectorXd z,
                                         NoiseModel noise, RobustKernel kernel)
    : Factor({i, j}, {type, type}, std::move(noise), kernel), z_(std::move(z)) {
  // Also: the measurement has the type's size and the type adds (not a pose).
  checkResidualDim(
      "BetweenVectorFactor",
      !type.isPose() && z_.size() == type.tangentDim() && residualDim() == type.tangentDim(),
      residualDim(), static_cast<int>(z_.size()));
}

bool BetweenVectorFactor::evaluateError(const double* const* x, double* error,
                                        double* const* jacobians) const {
  const int n = static_cast<int>(z_.size());
  for (int k = 0; k < n; ++k) error[k] = x[1][k] - x[0][k] - z_[k];
  if (jacobians == nullptr) return true;
  for (int b = 0; b < 2; ++b) {
    if (jacobians[b] == nullptr) continue;
    for (int r = 0; r < n; ++r)
      for (int c = 0; c < n; ++c) jacobians[b][r * n + c] = r == c ? (b == 0 ? -1.0 : 1.0) : 0.0;
  }
  return true;
}

}  // namespace omnimapper::core
