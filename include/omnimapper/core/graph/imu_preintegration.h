// IMU preintegration on the manifold after Forster, Carlone, Dellaert and
// Scaramuzza, "On-Manifold Preintegration for Real-Time Visual-Inertial
// Odometry", IEEE T-RO 2017 (equation numbers below refer to that paper).
//
// Model (IMU frame S, world frame W, gravity g in W, e.g. (0, 0, -9.81)):
//   gyro  w~ = w_WS^S + b_g + eta_g           (rad/s)
//   accel a~ = R_WS^T (a_W - g) + b_a + eta_a  (m/s^2; a resting IMU reads -R^T g)
// eta_* are white (continuous densities sigma_g, sigma_a), the biases random
// walks (densities sigma_bg, sigma_ba). Between two states i and j the
// accumulator keeps, for the bias b_bar it integrated with (eq. 33-35):
//   dR = prod_k Exp((w~_k - bg_bar) dt_k)
//   dv = sum_k dR_ik (a~_k - ba_bar) dt_k
//   dp = sum_k dv_ik dt_k + 1/2 dR_ik (a~_k - ba_bar) dt_k^2
// which hold exactly when each sample is constant over its dt_k (zero-order
// hold; the sample at t_k covers [t_k, t_k + dt_k)). Also kept: the 9x9
// covariance of the preintegration noise (dphi, dv, dp) propagated step by
// step (eq. 62-63, discrete white noise sigma / sqrt(dt)), and the bias
// Jacobians (appendix B) that correct dR, dv, dp to first order for another
// bias without re-integrating (eq. 44).
//
// Bias layout everywhere (ImuBias::vector(), the 6-vector variable of the
// factor graph): (b_g x, y, z [rad/s], b_a x, y, z [m/s^2]), the EuRoC
// ground-truth order. Biases are in the IMU frame.
//
// Extrinsic: the factor graph holds body poses T_world_body; the IMU sits at
// T_body_imu (ImuPreintegrationOptions). The IMU state is T_world_imu =
// T_world_body * T_body_imu, and the velocity state is the world-frame
// velocity of the IMU origin (the body origin's when T_body_imu has no
// translation, as EuRoC's imu0).
//
// Thread-safety: a PreintegratedImu is a value type; integrate() mutates it,
// const members are safe to call concurrently. Ownership: plain values.
#pragma once

#include <Eigen/Core>
#include <string>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/math/pose3.h"

namespace omnimapper::core {

using Vector9d = Eigen::Matrix<double, 9, 1>;
using Matrix9d = Eigen::Matrix<double, 9, 9>;

/// Gyro and accelerometer biases, in the IMU frame.
struct ImuBias {
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< rad/s
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< m/s^2

  /// (gyro, accel), the layout of the bias variable.
  Vector6d vector() const {
    Vector6d v;
    v << gyro, accel;
    return v;
  }
  /// From (gyro, accel); `v` points at 6 doubles.
  static ImuBias fromArray(const double* v) {
    ImuBias b;
    b.gyro = Eigen::Vector3d(v[0], v[1], v[2]);
    b.accel = Eigen::Vector3d(v[3], v[4], v[5]);
    return b;
  }
};

/// Noise densities of the IMU and the frames of the preintegration. Defaults:
/// EuRoC's ADIS16448 (imu0/sensor.yaml), gravity -9.81 m/s^2 along world z,
/// T_body_imu = identity.
struct ImuPreintegrationOptions {
  double gyro_noise_density = 1.6968e-4;                       ///< sigma_g, rad/s/sqrt(Hz), > 0
  double accel_noise_density = 2.0e-3;                         ///< sigma_a, m/s^2/sqrt(Hz), > 0
  double gyro_random_walk = 1.9393e-5;                         ///< sigma_bg, rad/s^2/sqrt(Hz), > 0
  double accel_random_walk = 3.0e-3;                           ///< sigma_ba, m/s^3/sqrt(Hz), > 0
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  ///< m/s^2, world frame, finite
  Pose3 T_body_imu;                                            ///< the IMU frame in the body frame

  /// Error naming the first field that is not positive/finite.
  Status validate() const;
};

/// The IMU's nominal state at one time: body pose and IMU velocity (see the
/// file comment for the frames).
struct NavState {
  Pose3 T_world_body;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, world frame, of the IMU origin
};

/// The preintegrated measurement dR, dv, dp corrected for a bias (eq. 44).
struct PreintegratedDelta {
  Eigen::Quaterniond dR = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();
  Eigen::Vector3d dp = Eigen::Vector3d::Zero();
};

class PreintegratedImu {
 public:
  /// Starts an empty interval (dt = 0, identity delta, zero covariance) at
  /// the bias `bias_hat`. Does not validate `options` (ImuFactor::create and
  /// callers that take options from a config do).
  explicit PreintegratedImu(const ImuPreintegrationOptions& options = ImuPreintegrationOptions(),
                            const ImuBias& bias_hat = ImuBias());

  /// Adds one sample held for `dt` seconds (IMU frame, rad/s and m/s^2).
  /// Error, and nothing changes, when dt is not a positive finite number or a
  /// measurement is not finite.
  Status integrate(const Eigen::Vector3d& gyro, const Eigen::Vector3d& accel, double dt);
  /// Back to an empty interval with a new linearisation bias.
  void reset(const ImuBias& bias_hat);

  const ImuPreintegrationOptions& options() const { return options_; }
  const ImuBias& biasHat() const { return bias_hat_; }
  double deltaT() const { return dt_; }  ///< s, the integrated time
  int numSamples() const { return samples_; }
  const Eigen::Quaterniond& deltaR() const { return dR_; }  ///< at biasHat()
  const Eigen::Vector3d& deltaV() const { return dv_; }     ///< m/s, at biasHat()
  const Eigen::Vector3d& deltaP() const { return dp_; }     ///< m, at biasHat()
  /// Covariance of (dphi, dv, dp) (rad, m/s, m), eq. 63.
  const Matrix9d& covariance() const { return cov_; }

  /// Bias Jacobians at biasHat() (appendix B): dR on the right tangent
  /// (dR(b) ~ dR Exp(dR_dbg (bg - bg_hat))), dv and dp additive.
  const Eigen::Matrix3d& dR_dbg() const { return dR_dbg_; }
  const Eigen::Matrix3d& dv_dbg() const { return dv_dbg_; }
  const Eigen::Matrix3d& dv_dba() const { return dv_dba_; }
  const Eigen::Matrix3d& dp_dbg() const { return dp_dbg_; }
  const Eigen::Matrix3d& dp_dba() const { return dp_dba_; }

  /// dR, dv, dp for the bias `bias`, corrected to first order (eq. 44).
  PreintegratedDelta corrected(const ImuBias& bias) const;
  /// The state at j from the state at i and the bias over [i, j]
  /// (eq. 38 with corrected()). Frames as in the file comment.
  NavState predict(const NavState& state_i, const ImuBias& bias) const;

 private:
  ImuPreintegrationOptions options_;
  ImuBias bias_hat_;
  double dt_ = 0.0;
  int samples_ = 0;
  Eigen::Quaterniond dR_ = Eigen::Quaterniond::Identity();
  Eigen::Vector3d dv_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d dp_ = Eigen::Vector3d::Zero();
  Matrix9d cov_ = Matrix9d::Zero();
  Eigen::Matrix3d dR_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dv_dba_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dbg_ = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d dp_dba_ = Eigen::Matrix3d::Zero();
};

}  // namespace omnimapper::core
