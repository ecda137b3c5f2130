// GroundTruth: the continuous-time true motion of the robot's base frame.
//
// Model: a unicycle in the driving plane (Scenario::T_world_plane) whose
// forward acceleration a and yaw acceleration alpha are held constant over
// each control interval of 1 / control_rate_hz seconds, so speed v(t) and yaw
// rate w(t) are continuous and piecewise linear. The controls come from a
// pure-pursuit follower of the scenario's waypoint loop with the scenario's
// MotionLimits (bounded speed, acceleration, yaw rate and yaw acceleration;
// braking before corners). Positions inside an interval are the exact
// integral of the unicycle ODE, evaluated by 8-point Gauss-Legendre
// quadrature (error far below 1e-12 m over one interval), so every sensor,
// however it samples the motion, sees the same trajectory.
//
// Time: seconds since the start of the trajectory, t in [0, duration()].
// Frames: the base frame has x forward, y left, z up (the plane normal).
// Thread-safety: immutable after generate(); all queries are const.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/sim/scenario.h"

namespace omnimapper::sim {

struct TrajectoryOptions {
  double control_rate_hz = 100.0;  ///< rate of the piecewise-linear speed profile, [10, 10000]
  int laps = 1;                    ///< loops driven when duration_s == 0, >= 1
  double duration_s = 0.0;         ///< > 0: drive exactly this long, looping as needed
};

/// Derivatives of the motion at one instant, in the base frame.
struct Kinematics {
  double speed = 0.0;                                          ///< v, m/s along base x
  double yaw_rate = 0.0;                                       ///< w, rad/s about base z
  double accel = 0.0;                                          ///< dv/dt, m/s^2
  double yaw_accel = 0.0;                                      ///< dw/dt, rad/s^2
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s, base frame
  /// Acceleration minus gravity (what an accelerometer reads), base frame, m/s^2.
  Eigen::Vector3d specific_force = Eigen::Vector3d::Zero();
};

class GroundTruth {
 public:
  static constexpr double kGravity = 9.80665;  ///< m/s^2, standard gravity

  static core::Result<GroundTruth> generate(const Scenario& scenario,
                                            const TrajectoryOptions& options);

  double duration() const { return duration_; }
  /// The base pose in the plane frame at time t (clamped to [0, duration]).
  core::Pose2 planePose(double t) const;
  /// T_world_base at time t.
  core::Pose3 pose(double t) const;
  Kinematics kinematics(double t) const;
  const core::Pose3& T_world_plane() const { return T_world_plane_; }
  /// Driven distance from 0 to t (m).
  double distance(double t) const;

 private:
  struct Knot {
    double x, y, theta, v, w, a, alpha, s;  // s = distance driven at the knot
  };
  void locate(double t, std::size_t* k, double* tau) const;

  std::vector<Knot> knots_;
  double dt_ = 0.01;
  double duration_ = 0.0;
  core::Pose3 T_world_plane_;
};

}  // namespace omnimapper::sim
