// Inertial factors: the preintegrated IMU factor of Forster et al. (T-RO 2017,
// eq. 45) and the bias random walk between two bias states.
//
// ImuFactor on (pose_i: Pose3, vel_i: Vector3, bias_i: Vector6, pose_j: Pose3,
// vel_j: Vector3), in this key order. Poses are T_world_body, velocities the
// world-frame velocity of the IMU origin (m/s), the bias (b_g, b_a) in the IMU
// frame (imu_preintegration.h). With T_world_imu = T_world_body * T_body_imu
// = (R, p), dt the preintegrated time, g the gravity and (dR, dv, dp) the
// preintegrated delta corrected to first order for bias_i (eq. 44), the
// 9-dimensional error is
//   e_R = Log(dR^T R_i^T R_j)                           rad
//   e_v = R_i^T (v_j - v_i - g dt) - dv                 m/s
//   e_p = R_i^T (p_j - p_i - v_i dt - g dt^2 / 2) - dp  m
// in the order (rotation, velocity, position), the order of
// PreintegratedImu::covariance(), which ImuFactor::create() uses as the noise
// model. The bias at the linearisation is bias_i (the value the solver
// holds); the correction is about the bias the measurement was integrated
// with. The factor does not constrain bias_j: pair it with a
// BiasRandomWalkFactor.
//
// Jacobians are analytic (Forster appendix C) on the tangent spaces of the
// shared retraction (variable.h): a pose moves as (R Exp(d_phi), t + R d_rho)
// with tangent order (rho, phi), velocities and biases add.
//
// Thread-safety and ownership as every Factor (factor.h): immutable, const
// evaluation safe from several threads.
#pragma once

#include <memory>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/imu_preintegration.h"

namespace omnimapper::core {

class ImuFactor : public Factor {
 public:
  /// With the preintegration's covariance as the noise model. Error when the
  /// options do not validate, nothing was integrated, or the covariance is
  /// not positive definite.
  static Result<std::shared_ptr<const ImuFactor>> create(Key pose_i, Key vel_i, Key bias_i,
                                                         Key pose_j, Key vel_j,
                                                         const PreintegratedImu& pim,
                                                         RobustKernel kernel = RobustKernel());
  /// With an explicit 9-dimensional noise model (aborts on another size,
  /// like every factor constructor).
  ImuFactor(Key pose_i, Key vel_i, Key bias_i, Key pose_j, Key vel_j, PreintegratedImu pim,
            NoiseModel noise, RobustKernel kernel = RobustKernel());

  std::string typeName() const override { return "ImuPreintegrated"; }
  const PreintegratedImu& preintegrated() const { return pim_; }

  /// The unwhitened 9-vector error at the given states (the header's formula).
  Vector9d error(const Pose3& T_world_body_i, const Eigen::Vector3d& v_i, const ImuBias& bias_i,
                 const Pose3& T_world_body_j, const Eigen::Vector3d& v_j) const;

 protected:
  bool evaluateError(const double* const* x, double* error,
                     double* const* jacobians) const override;

 private:
  PreintegratedImu pim_;
};

/// The bias random walk b_j - b_i ~ N(0, diag(sigma_bg^2 dt I3, sigma_ba^2 dt I3))
/// between two Vector6 bias variables (b_g, b_a): a BetweenVectorFactor with a
/// zero measurement and the random-walk noise of an interval of dt seconds.
class BiasRandomWalkFactor : public BetweenVectorFactor {
 public:
  /// Error when dt is not a positive finite number or the options do not validate.
  static Result<std::shared_ptr<const BiasRandomWalkFactor>> create(
      Key bias_i, Key bias_j, double dt, const ImuPreintegrationOptions& options,
      RobustKernel kernel = RobustKernel());
  BiasRandomWalkFactor(Key bias_i, Key bias_j, NoiseModel noise,
                       RobustKernel kernel = RobustKernel());

  std::string typeName() const override { return "BiasRandomWalk"; }
};

}  // namespace omnimapper::core
