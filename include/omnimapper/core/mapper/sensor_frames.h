// SensorFrames: the sensor-to-base transforms T_base_sensor, one per sensor
// id, either static (a calibrated extrinsic) or time-varying (a functor of the
// dataset time, e.g. a pan-tilt unit or a spinning mount), as in the
// OmniMapper paper's transform functors.
//
// Every factor handed to the Mapper is expressed for the base frame; plugins
// use these transforms to map their sensor-frame measurements:
//   point:     p_base = T_base_sensor(t) * p_sensor
//   relative:  T_base(ti)_base(tj) = T_base_sensor(ti) * T_si_sj * T_base_sensor(tj)^-1
//
// 2D/3D: a sensor registered with a Pose3 can be queried as Pose2 when its
// extrinsic is planar (roll, pitch and z within `planar_tolerance`), giving
// (x, y, yaw); a Pose2 extrinsic lifts to Pose3 with z = 0 and no roll/pitch.
//
// Thread-safety: configure (set*) before the run; afterwards the const
// queries may be called from any thread. Time-varying functors must be
// thread-safe and must not call back into SensorFrames.
#pragma once

#include <functional>
#include <map>
#include <string>
#include <variant>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::core {

class SensorFrames {
 public:
  using Functor3 = std::function<Pose3(Timestamp)>;
  using Functor2 = std::function<Pose2(Timestamp)>;

  /// Tolerance (metres for z, radians for roll/pitch) below which a Pose3
  /// extrinsic counts as planar for Pose2 queries.
  explicit SensorFrames(double planar_tolerance = 1e-6) : planar_tolerance_(planar_tolerance) {}

  /// Registers or replaces the transform of `sensor`.
  void setStatic(const std::string& sensor, const Pose3& T_base_sensor);
  void setStatic(const std::string& sensor, const Pose2& T_base_sensor);
  /// A null functor is rejected.
  Status setDynamic(const std::string& sensor, Functor3 T_base_sensor);
  Status setDynamic(const std::string& sensor, Functor2 T_base_sensor);

  bool contains(const std::string& sensor) const { return frames_.count(sensor) > 0; }
  bool isDynamic(const std::string& sensor) const;
  std::vector<std::string> sensors() const;  ///< sorted

  /// T_base_sensor at dataset time t. Error for an unknown sensor (listing the
  /// known ones) or, for Pose2, a non-planar extrinsic.
  Result<Pose3> T_base_sensor3(const std::string& sensor, Timestamp t) const;
  Result<Pose2> T_base_sensor2(const std::string& sensor, Timestamp t) const;

  /// Point measured in the sensor frame at t, in the base frame.
  Result<Eigen::Vector3d> pointToBase(const std::string& sensor, Timestamp t,
                                      const Eigen::Vector3d& p_sensor) const;
  Result<Eigen::Vector2d> pointToBase(const std::string& sensor, Timestamp t,
                                      const Eigen::Vector2d& p_sensor) const;
  /// Sensor motion T_si_sj (sensor at ti to sensor at tj) as base motion.
  Result<Pose3> relativeToBase(const std::string& sensor, Timestamp ti, Timestamp tj,
                               const Pose3& T_si_sj) const;
  Result<Pose2> relativeToBase(const std::string& sensor, Timestamp ti, Timestamp tj,
                               const Pose2& T_si_sj) const;

 private:
  using Entry = std::variant<Pose3, Pose2, Functor3, Functor2>;
  const Entry* lookup(const std::string& sensor, Status* error) const;

  double planar_tolerance_;
  std::map<std::string, Entry> frames_;
};

/// (x, y, yaw) of a Pose3; error when z, roll or pitch exceed `tolerance`.
Result<Pose2> toPlanar(const Pose3& pose, double tolerance);
/// Pose3 with z = 0 and rotation about z by theta.
Pose3 liftToPose3(const Pose2& pose);

}  // namespace omnimapper::core
