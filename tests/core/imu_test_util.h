// Shared fixtures of the IMU tests: seeded smooth IMU sequences and their
// preintegration (tests only).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "numeric_jacobian.h"
#include "omnimapper/core/graph/imu_preintegration.h"

namespace omnimapper::testing {

struct ImuSampleValue {
  Eigen::Vector3d gyro;   ///< rad/s
  Eigen::Vector3d accel;  ///< m/s^2
  double dt;              ///< s
};

/// `n` samples of a smoothly varying IMU (rotation rates up to ~1 rad/s,
/// specific force around 9.81 m/s^2 with ~2 m/s^2 of motion), period dt.
inline std::vector<ImuSampleValue> smoothImuSequence(Random& rng, int n, double dt) {
  const Eigen::Vector3d w0 = rng.vec3(0.8), w1 = rng.vec3(0.6);
  const Eigen::Vector3d a0 = Eigen::Vector3d(0.0, 0.0, 9.81) + rng.vec3(2.0), a1 = rng.vec3(1.5);
  const double f = rng.uniform(0.5, 2.0);
  std::vector<ImuSampleValue> out;
  for (int k = 0; k < n; ++k) {
    const double t = k * dt;
    out.push_back({w0 + w1 * std::sin(f * t), a0 + a1 * std::cos(1.3 * f * t), dt});
  }
  return out;
}

/// Preintegrates `samples` from an empty interval at `bias_hat`.
inline core::PreintegratedImu preintegrate(const std::vector<ImuSampleValue>& samples,
                                           const core::ImuPreintegrationOptions& options,
                                           const core::ImuBias& bias_hat) {
  core::PreintegratedImu pim(options, bias_hat);
  for (const auto& s : samples) {
    const core::Status st = pim.integrate(s.gyro, s.accel, s.dt);
    EXPECT_TRUE(st.ok()) << st.message();
  }
  return pim;
}

inline core::ImuBias randomBias(Random& rng, double gyro, double accel) {
  core::ImuBias b;
  b.gyro = rng.vec3(gyro);
  b.accel = rng.vec3(accel);
  return b;
}

}  // namespace omnimapper::testing
