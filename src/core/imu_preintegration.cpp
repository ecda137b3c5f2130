#include "omnimapper/core/graph/imu_preintegration.h"

#include <cmath>

#include "omnimapper/core/math/so3.h"

namespace omnimapper::core {

namespace {

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

}  // namespace

Status ImuPreintegrationOptions::validate() const {
  struct Field {
    const char* name;
    double value;
  };
  const Field fields[] = {{"gyro_noise_density", gyro_noise_density},
                          {"accel_noise_density", accel_noise_density},
                          {"gyro_random_walk", gyro_random_walk},
                          {"accel_random_walk", accel_random_walk}};
  for (const Field& f : fields) {
    if (!positiveFinite(f.value)) {
      return Status::Error(std::string("imu: ") + f.name + " must be a positive number, got " +
                           std::to_string(f.value));
    }
  }
  if (!gravity.allFinite()) return Status::Error("imu: gravity must be finite");
  if (!T_body_imu.translation().allFinite() || !T_body_imu.rotation().coeffs().allFinite()) {
    return Status::Error("imu: T_body_imu must be finite");
  }
  return Status::Ok();
}

PreintegratedImu::PreintegratedImu(const ImuPreintegrationOptions& options, const ImuBias& bias_hat)
    : options_(options), bias_hat_(bias_hat) {}

void PreintegratedImu::reset(const ImuBias& bias_hat) {
  *this = PreintegratedImu(options_, bias_hat);
}

Status PreintegratedImu::integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel,
                                   double dt) {
  if (!positiveFinite(dt)) {
    return Status::Error("imu: sample period must be a positive number of seconds, got " +
                         std::to_string(dt));
  }
  if (!gyro.allFinite() || !accel.allFinite()) {
    return Status::Error("imu: non-finite gyro or accelerometer sample");
  }
  const Eigen::Vector3d w = gyro - bias_hat_.gyro;
  const Eigen::Vector3d a = accel - bias_hat_.accel;
  const double dt2 = dt * dt;
  const Eigen::Matrix3d dR = dR_.toRotationMatrix();  // dR_ik
  const Eigen::Matrix3d a_hat = hat(a);
  const Eigen::Vector3d theta = w * dt;
  const Eigen::Quaterniond dR_step = expQuaternion(theta);  // dR_k,k+1
  const Eigen::Matrix3d dR_step_T = dR_step.toRotationMatrix().transpose();
  const Eigen::Matrix3d Jr = rightJacobianSO3(theta);

  // Covariance (eq. 62-63), on (dphi, dv, dp): eta_k+1 = A eta_k + B_g eta_g + B_a eta_a with
  // the discrete noise covariances sigma^2 / dt, so B Sigma_d B^T carries sigma^2 * dt etc.
  Matrix9d A = Matrix9d::Identity();
  A.block<3, 3>(0, 0) = dR_step_T;
  A.block<3, 3>(3, 0) = -dR * a_hat * dt;
  A.block<3, 3>(6, 0) = -0.5 * dR * a_hat * dt2;
  A.block<3, 3>(6, 3) = Eigen::Matrix3d::Identity() * dt;
  Eigen::Matrix<double, 9, 3> Bg = Eigen::Matrix<double, 9, 3>::Zero();
  Bg.block<3, 3>(0, 0) = Jr * dt;
  Eigen::Matrix<double, 9, 3> Ba = Eigen::Matrix<double, 9, 3>::Zero();
  Ba.block<3, 3>(3, 0) = dR * dt;
  Ba.block<3, 3>(6, 0) = 0.5 * dR * dt2;
  const double var_g = options_.gyro_noise_density * options_.gyro_noise_density / dt;
  const double var_a = options_.accel_noise_density * options_.accel_noise_density / dt;
  cov_ = A * cov_ * A.transpose() + var_g * Bg * Bg.transpose() + var_a * Ba * Ba.transpose();
  cov_ = 0.5 * (cov_ + cov_.transpose());  // keep it exactly symmetric over many steps

  // Bias Jacobians (appendix B). Position first, then velocity, then rotation: each update
  // reads the previous step's values (dR_ik, dv_ik and their Jacobians).
  const Eigen::Matrix3d dR_a_hat_dR_dbg = dR * a_hat * dR_dbg_;
  dp_dba_ += dv_dba_ * dt - 0.5 * dR * dt2;
  dp_dbg_ += dv_dbg_ * dt - 0.5 * dR_a_hat_dR_dbg * dt2;
  dv_dba_ -= dR * dt;
  dv_dbg_ -= dR_a_hat_dR_dbg * dt;
  dR_dbg_ = dR_step_T * dR_dbg_ - Jr * dt;

  // The deltas (eq. 35), same order.
  dp_ += dv_ * dt + 0.5 * dR * a * dt2;
  dv_ += dR * a * dt;
  dR_ = (dR_ * dR_step).normalized();
  dt_ += dt;
  ++samples_;
  return Status::Ok();
}

PreintegratedDelta PreintegratedImu::corrected(const ImuBias& bias) const {
  const Eigen::Vector3d dbg = bias.gyro - bias_hat_.gyro;
  const Eigen::Vector3d dba = bias.accel - bias_hat_.accel;
  PreintegratedDelta d;
  d.dR = (dR_ * expQuaternion(dR_dbg_ * dbg)).normalized();
  d.dv = dv_ + dv_dbg_ * dbg + dv_dba_ * dba;
  d.dp = dp_ + dp_dbg_ * dbg + dp_dba_ * dba;
  return d;
}

NavState PreintegratedImu::predict(const NavState& state_i, const ImuBias& bias) const {
  // Eq. 38 on the IMU frame: T_world_imu = T_world_body * T_body_imu.
  const PreintegratedDelta d = corrected(bias);
  const Pose3 T_wi = state_i.T_world_body * options_.T_body_imu;
  const Eigen::Quaterniond& R_i = T_wi.rotation();
  const Eigen::Vector3d& g = options_.gravity;
  const Eigen::Vector3d& v_i = state_i.velocity;
  const Pose3 T_wj(R_i * d.dR, T_wi.translation() + v_i * dt_ + 0.5 * g * dt_ * dt_ + R_i * d.dp);
  NavState out;
  out.T_world_body = T_wj * options_.T_body_imu.inverse();
  out.velocity = v_i + g * dt_ + R_i * d.dv;
  return out;
}

}  // namespace omnimapper::core
