#include "omnimapper/core/graph/imu_factor.h"

#include <cmath>

#include "omnimapper/core/math/so3.h"

namespace omnimapper::core {

namespace {

template <int N>
using RowJac = Eigen::Matrix<double, 9, N, Eigen::RowMajor>;

// The IMU-frame quantities of one evaluation, shared by error() and the Jacobians.
struct Terms {
  Eigen::Matrix3d R_i, R_j;
  Eigen::Vector3d e_R;
  Eigen::Vector3d v_term;  // R_i^T (v_j - v_i - g dt)
  Eigen::Vector3d p_term;  // R_i^T (p_j - p_i - v_i dt - g dt^2 / 2)
  Vector9d error;
  Eigen::Vector3d dbg;
};

Terms computeTerms(const PreintegratedImu& pim, const Pose3& T_wb_i, const Eigen::Vector3d& v_i,
                   const ImuBias& bias, const Pose3& T_wb_j, const Eigen::Vector3d& v_j) {
  const ImuPreintegrationOptions& o = pim.options();
  const Pose3 T_i = T_wb_i * o.T_body_imu;
  const Pose3 T_j = T_wb_j * o.T_body_imu;
  const double dt = pim.deltaT();
  const Eigen::Vector3d& g = o.gravity;
  const PreintegratedDelta d = pim.corrected(bias);
  Terms t;
  t.R_i = T_i.rotationMatrix();
  t.R_j = T_j.rotationMatrix();
  t.dbg = bias.gyro - pim.biasHat().gyro;
  // Eq. 45. The rotation error goes through quaternions: Log is exact up to pi.
  t.e_R = logQuaternion(d.dR.conjugate() * T_i.rotation().conjugate() * T_j.rotation());
  t.v_term = t.R_i.transpose() * (v_j - v_i - g * dt);
  t.p_term =
      t.R_i.transpose() * (T_j.translation() - T_i.translation() - v_i * dt - 0.5 * g * dt * dt);
  t.error << t.e_R, t.v_term - d.dv, t.p_term - d.dp;
  return t;
}

}  // namespace

Result<std::shared_ptr<const ImuFactor>> ImuFactor::create(Key pose_i, Key vel_i, Key bias_i,
                                                           Key pose_j, Key vel_j,
                                                           const PreintegratedImu& pim,
                                                           RobustKernel kernel) {
  if (Status s = pim.options().validate(); !s) return s;
  if (pim.numSamples() == 0 || !(pim.deltaT() > 0.0)) {
    return Status::Error("ImuFactor " + pose_i.toString() + " -> " + pose_j.toString() +
                         ": no IMU sample was integrated");
  }
  auto noise = NoiseModel::fromCovariance(pim.covariance());
  if (!noise.ok()) {
    return Status::Error("ImuFactor " + pose_i.toString() + " -> " + pose_j.toString() +
                         ": preintegrated covariance: " + noise.error());
  }
  return std::shared_ptr<const ImuFactor>(std::make_shared<ImuFactor>(
      pose_i, vel_i, bias_i, pose_j, vel_j, pim, std::move(noise).value(), kernel));
}

ImuFactor::ImuFactor(Key pose_i, Key vel_i, Key bias_i, Key pose_j, Key vel_j, PreintegratedImu pim,
                     NoiseModel noise, RobustKernel kernel)
    : Factor({pose_i, vel_i, bias_i, pose_j, vel_j},
             {VariableType::pose3(), VariableType::vector(3), VariableType::vector(6),
              VariableType::pose3(), VariableType::vector(3)},
             std::move(noise), kernel),
      pim_(std::move(pim)) {
  checkResidualDim("ImuFactor", residualDim() == 9, residualDim(), 9);
}

Vector9d ImuFactor::error(const Pose3& T_world_body_i, const Eigen::Vector3d& v_i,
                          const ImuBias& bias_i, const Pose3& T_world_body_j,
                          const Eigen::Vector3d& v_j) const {
  return computeTerms(pim_, T_world_body_i, v_i, bias_i, T_world_body_j, v_j).error;
}

// Jacobians (Forster appendix C) are first taken w.r.t. the IMU poses T_world_imu, then
// chained to the body poses: perturbing T_wb by (Exp(d_phi), d_rho) perturbs
// T_wi = T_wb T_bs by (Exp(R_bs^T d_phi), R_bs^T (d_rho - [p_bs]x d_phi)), i.e. by
// Adj(T_bs^-1) in (rho, phi) order.
bool ImuFactor::evaluateError(const double* const* x, double* error,
                              double* const* jacobians) const {
  const Pose3 T_i = Pose3::fromArray(x[0]);
  const Pose3 T_j = Pose3::fromArray(x[3]);
  const Eigen::Map<const Eigen::Vector3d> v_i(x[1]);
  const Eigen::Map<const Eigen::Vector3d> v_j(x[4]);
  const ImuBias bias = ImuBias::fromArray(x[2]);
  const Terms t = computeTerms(pim_, T_i, v_i, bias, T_j, v_j);
  Eigen::Map<Vector9d>{error} = t.error;
  if (jacobians == nullptr) return true;

  const double dt = pim_.deltaT();
  const Eigen::Matrix3d Jr_inv = rightJacobianInverseSO3(t.e_R);
  const Eigen::Matrix3d R_iT = t.R_i.transpose();
  const Pose3& T_bs = pim_.options().T_body_imu;
  const Matrix6d to_body = T_bs.inverse().Adjoint();

  if (jacobians[0] != nullptr) {
    RowJac<6> J = RowJac<6>::Zero();
    J.block<3, 3>(0, 3) = -Jr_inv * t.R_j.transpose() * t.R_i;
    J.block<3, 3>(3, 3) = hat(t.v_term);
    J.block<3, 3>(6, 0) = -Eigen::Matrix3d::Identity();
    J.block<3, 3>(6, 3) = hat(t.p_term);
    Eigen::Map<RowJac<6>>{jacobians[0]} = J * to_body;
  }
  if (jacobians[1] != nullptr) {
    Eigen::Map<RowJac<3>> J(jacobians[1]);
    J.setZero();
    J.block<3, 3>(3, 0) = -R_iT;
    J.block<3, 3>(6, 0) = -R_iT * dt;
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<RowJac<6>> J(jacobians[2]);
    J.setZero();
    // d Log(Exp(J_g dbg)^T C) / d dbg = -Jr^-1(e_R) Exp(e_R)^T Jr(J_g dbg) J_g.
    const Eigen::Matrix3d exp_eR_T = expQuaternion(t.e_R).toRotationMatrix().transpose();
    J.block<3, 3>(0, 0) =
        -Jr_inv * exp_eR_T * rightJacobianSO3(pim_.dR_dbg() * t.dbg) * pim_.dR_dbg();
    J.block<3, 3>(3, 0) = -pim_.dv_dbg();
    J.block<3, 3>(3, 3) = -pim_.dv_dba();
    J.block<3, 3>(6, 0) = -pim_.dp_dbg();
    J.block<3, 3>(6, 3) = -pim_.dp_dba();
  }
  if (jacobians[3] != nullptr) {
    RowJac<6> J = RowJac<6>::Zero();
    J.block<3, 3>(0, 3) = Jr_inv;
    J.block<3, 3>(6, 0) = R_iT * t.R_j;
    Eigen::Map<RowJac<6>>{jacobians[3]} = J * to_body;
  }
  if (jacobians[4] != nullptr) {
    Eigen::Map<RowJac<3>> J(jacobians[4]);
    J.setZero();
    J.block<3, 3>(3, 0) = R_iT;
  }
  return true;
}

Result<std::shared_ptr<const BiasRandomWalkFactor>> BiasRandomWalkFactor::create(
    Key bias_i, Key bias_j, double dt, const ImuPreintegrationOptions& options,
    RobustKernel kernel) {
  if (!std::isfinite(dt) || !(dt > 0.0)) {
    return Status::Error("BiasRandomWalkFactor " + bias_i.toString() + " -> " + bias_j.toString() +
                         ": dt must be a positive number of seconds, got " + std::to_string(dt));
  }
  if (Status s = options.validate(); !s) return s;
  // The random walk over dt: sigma_c * sqrt(dt) per axis.
  Eigen::VectorXd sigmas(6);
  sigmas << Eigen::Vector3d::Constant(options.gyro_random_walk * std::sqrt(dt)),
      Eigen::Vector3d::Constant(options.accel_random_walk * std::sqrt(dt));
  auto noise = NoiseModel::fromSigmas(sigmas);
  if (!noise.ok()) return noise.status();
  return std::shared_ptr<const BiasRandomWalkFactor>(
      std::make_shared<BiasRandomWalkFactor>(bias_i, bias_j, std::move(noise).value(), kernel));
}

BiasRandomWalkFactor::BiasRandomWalkFactor(Key bias_i, Key bias_j, NoiseModel noise,
                                           RobustKernel kernel)
    : BetweenVectorFactor(bias_i, bias_j, VariableType::vector(6), Eigen::VectorXd::Zero(6),
                          std::move(noise), kernel) {}

}  // namespace omnimapper::core
