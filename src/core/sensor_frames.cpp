#include "omnimapper/core/mapper/sensor_frames.h"

#include <cmath>

namespace omnimapper::core {

Result<Pose2> toPlanar(const Pose3& pose, double tolerance) {
  const Eigen::Matrix3d R = pose.rotationMatrix();
  // The base z axis must stay vertical: its tilt is the angle between R e_z and e_z.
  const double tilt = std::acos(std::clamp(R(2, 2), -1.0, 1.0));
  const double z = pose.translation().z();
  if (tilt > tolerance || std::abs(z) > tolerance) {
    return Status::Error("transform is not planar (z = " + std::to_string(z) +
                         " m, tilt = " + std::to_string(tilt) + " rad; tolerance " +
                         std::to_string(tolerance) + ")");
  }
  return Pose2(pose.translation().x(), pose.translation().y(), std::atan2(R(1, 0), R(0, 0)));
}

Pose3 liftToPose3(const Pose2& pose) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(pose.theta(), Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(pose.x(), pose.y(), 0.0));
}

void SensorFrames::setStatic(const std::string& sensor, const Pose3& T_base_sensor) {
  frames_[sensor] = T_base_sensor;
}

void SensorFrames::setStatic(const std::string& sensor, const Pose2& T_base_sensor) {
  frames_[sensor] = T_base_sensor;
}

Status SensorFrames::setDynamic(const std::string& sensor, Functor3 T_base_sensor) {
  if (!T_base_sensor) return Status::Error("sensor '" + sensor + "': null transform functor");
  frames_[sensor] = std::move(T_base_sensor);
  return Status::Ok();
}

Status SensorFrames::setDynamic(const std::string& sensor, Functor2 T_base_sensor) {
  if (!T_base_sensor) return Status::Error("sensor '" + sensor + "': null transform functor");
  frames_[sensor] = std::move(T_base_sensor);
  return Status::Ok();
}

bool SensorFrames::isDynamic(const std::string& sensor) const {
  auto it = frames_.find(sensor);
  return it != frames_.end() && (std::holds_alternative<Functor3>(it->second) ||
                                 std::holds_alternative<Functor2>(it->second));
}

std::vector<std::string> SensorFrames::sensors() const {
  std::vector<std::string> out;
  for (const auto& [name, e] : frames_) out.push_back(name);
  return out;
}

const SensorFrames::Entry* SensorFrames::lookup(const std::string& sensor, Status* error) const {
  auto it = frames_.find(sensor);
  if (it != frames_.end()) return &it->second;
  std::string msg = "no sensor-to-base transform for sensor '" + sensor + "'; known:";
  if (frames_.empty()) msg += " (none)";
  for (const auto& [name, e] : frames_) msg += " " + name;
  *error = Status::Error(msg);
  return nullptr;
}

Result<Pose3> SensorFrames::T_base_sensor3(const std::string& sensor, Timestamp t) const {
  Status error;
  const Entry* e = lookup(sensor, &error);
  if (e == nullptr) return error;
  if (const auto* p = std::get_if<Pose3>(e)) return *p;
  if (const auto* p = std::get_if<Pose2>(e)) return liftToPose3(*p);
  if (const auto* f = std::get_if<Functor3>(e)) return (*f)(t);
  return liftToPose3(std::get<Functor2>(*e)(t));
}

Result<Pose2> SensorFrames::T_base_sensor2(const std::string& sensor, Timestamp t) const {
  Status error;
  const Entry* e = lookup(sensor, &error);
  if (e == nullptr) return error;
  if (const auto* p = std::get_if<Pose2>(e)) return *p;
  if (const auto* f = std::get_if<Functor2>(e)) return (*f)(t);
  const Pose3 p3 =
      std::holds_alternative<Pose3>(*e) ? std::get<Pose3>(*e) : std::get<Functor3>(*e)(t);
  auto planar = toPlanar(p3, planar_tolerance_);
  if (!planar.ok()) return Status::Error("sensor '" + sensor + "': " + planar.error());
  return planar;
}

namespace {

// `T_base_sensor(t)` is the sensor's extrinsic at t, as T_base_sensor2 or T_base_sensor3.
template <typename PoseT, typename Extrinsic>
Result<typename PoseT::Point> pointInBase(const Extrinsic& T_base_sensor, Timestamp t,
                                          const typename PoseT::Point& p_sensor) {
  Result<PoseT> T = T_base_sensor(t);
  if (!T.ok()) return T.status();
  return typename PoseT::Point(*T * p_sensor);
}

template <typename PoseT, typename Extrinsic>
Result<PoseT> motionInBase(const Extrinsic& T_base_sensor, Timestamp ti, Timestamp tj,
                           const PoseT& T_si_sj) {
  Result<PoseT> Ti = T_base_sensor(ti);
  if (!Ti.ok()) return Ti.status();
  Result<PoseT> Tj = T_base_sensor(tj);
  if (!Tj.ok()) return Tj.status();
  // T_bi_bj = T_bi_si * T_si_sj * T_sj_bj, with T_b_s evaluated at each time.
  return *Ti * T_si_sj * Tj->inverse();
}

}  // namespace

Result<Eigen::Vector3d> SensorFrames::pointToBase(const std::string& sensor, Timestamp t,
                                                  const Eigen::Vector3d& p_sensor) const {
  const auto extrinsic = [&](Timestamp at) { return T_base_sensor3(sensor, at); };
  return pointInBase<Pose3>(extrinsic, t, p_sensor);
}

Result<Eigen::Vector2d> SensorFrames::pointToBase(const std::string& sensor, Timestamp t,
                                                  const Eigen::Vector2d& p_sensor) const {
  const auto extrinsic = [&](Timestamp at) { return T_base_sensor2(sensor, at); };
  return pointInBase<Pose2>(extrinsic, t, p_sensor);
}

Result<Pose3> SensorFrames::relativeToBase(const std::string& sensor, Timestamp ti, Timestamp tj,
                                           const Pose3& T_si_sj) const {
  const auto extrinsic = [&](Timestamp at) { return T_base_sensor3(sensor, at); };
  return motionInBase<Pose3>(extrinsic, ti, tj, T_si_sj);
}

Result<Pose2> SensorFrames::relativeToBase(const std::string& sensor, Timestamp ti, Timestamp tj,
                                           const Pose2& T_si_sj) const {
  const auto extrinsic = [&](Timestamp at) { return T_base_sensor2(sensor, at); };
  return motionInBase<Pose2>(extrinsic, ti, tj, T_si_sj);
}

}  // namespace omnimapper::core
