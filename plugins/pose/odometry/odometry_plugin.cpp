#include "omnimapper/plugins/odometry_plugin.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "omnimapper/core/mapper/mapper_context.h"
#include "omnimapper/io/numeric_record.h"
#include "omnimapper/plugins/csv_log_reader.h"
#include "omnimapper/plugins/vocabulary.h"
#include "plugin_params.h"
#include "plugin_registration.h"
#include "reader_params.h"

namespace omnimapper::plugins {

using core::Pose2;
using core::Pose3;
using core::RelativeMotion;

namespace {

// Variance floor: keeps the covariance positive definite for a robot that
// does not move when every time-based density is zero.
constexpr double kMinVariance = 1e-12;

bool finiteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

double yawOf(const Pose3& p) {
  const Eigen::Matrix3d r = p.rotationMatrix();
  return std::atan2(r(1, 0), r(0, 0));
}

Pose2 planar(const Pose3& p) { return Pose2(p.translation().x(), p.translation().y(), yawOf(p)); }

// The sensor motion *T (sensor frame, t0 to t1) re-expressed as the base's
// motion, and *T_bs = T_base_sensor at t0 for the covariance; false when the
// frames cannot answer at t0 or t1 (a time-varying extrinsic without data).
template <class PoseT>
bool sensorMotionInBase(const core::SensorFrames& frames, const std::string& sensor,
                        core::Timestamp t0, core::Timestamp t1, PoseT* T, PoseT* T_bs) {
  auto T_b = frames.relativeToBase(sensor, t0, t1, *T);
  core::Result<PoseT> extrinsic = [&] {
    if constexpr (std::is_same_v<PoseT, Pose2>) {
      return frames.T_base_sensor2(sensor, t0);
    } else {
      return frames.T_base_sensor3(sensor, t0);
    }
  }();
  if (!T_b.ok() || !extrinsic.ok()) return false;
  *T = *T_b;
  *T_bs = *extrinsic;
  return true;
}

// The `input` parameter's spellings, for reading it and for the error that names it.
constexpr core::EnumName<OdometryOptions::Input> kInputNames[] = {
    {OdometryOptions::Input::kAuto, "auto"},
    {OdometryOptions::Input::kPose, "pose"},
    {OdometryOptions::Input::kVelocity, "velocity"}};

}  // namespace

Status OdometryNoise::validate() const {
  for (double v :
       {translation_sigma_per_metre, translation_sigma_per_second, rotation_sigma_per_radian,
        rotation_sigma_per_metre, rotation_sigma_per_second}) {
    if (!finiteNonNegative(v))
      return Status::Error("odometry noise densities must be finite and >= 0");
  }
  if (translation_sigma_per_metre == 0.0 && translation_sigma_per_second == 0.0) {
    return Status::Error(
        "translation_sigma_per_metre and translation_sigma_per_second are both 0 (no translation "
        "noise: the odometry would be treated as exact)");
  }
  if (rotation_sigma_per_radian == 0.0 && rotation_sigma_per_metre == 0.0 &&
      rotation_sigma_per_second == 0.0) {
    return Status::Error("every rotation noise density is 0 (the odometry would be exact)");
  }
  return Status::Ok();
}

Status OdometryOptions::validate() const {
  if (file.empty() && sensors.empty()) {
    return Status::Error("odometry: give either `sensors` (samples from the dataset) or `file`");
  }
  if (!file.empty() && !sensors.empty()) {
    return Status::Error("odometry: give `sensors` or `file`, not both");
  }
  if (Status s = OdometryPlugin::schema().check(*this); !s) return s;
  if (Status s = noise.validate(); !s) return Status::Error("odometry: " + s.message());
  return Status::Ok();
}

const core::ParamSchema<OdometryOptions>& OdometryPlugin::schema() {
  using O = OdometryOptions;
  using core::ParamRange;
  return detail::schemaOnce<O>("odometry", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors,
            "sensor ids whose elements carry the samples (reserved: set from `sensors`)");
    s.path(
        "file", &O::file,
        "file mode: a `.csv` log read at creation instead of `sensors` (exactly one of the two)");
    s.text("frame_sensor", &O::frame_sensor,
           "sensor whose extrinsic maps the odometry into the base frame (empty: the first of "
           "`sensors`)");
    s.choice("input", &O::input, detail::choicesOf(kInputNames),
             "which columns to read (auto: pose columns when present)");
    const ParamRange range = ParamRange::closed(0.0, 1e6);
    const auto density = [](double OdometryNoise::*member) {
      return [member](O& o) -> double& { return o.noise.*member; };
    };
    s.real("translation_sigma_per_metre", density(&OdometryNoise::translation_sigma_per_metre),
           range, "m per √m travelled", "translation noise density (per axis)");
    s.real("translation_sigma_per_second", density(&OdometryNoise::translation_sigma_per_second),
           range, "m per √s",
           "translation noise over time (keeps a standing robot's covariance positive)");
    s.real("rotation_sigma_per_radian", density(&OdometryNoise::rotation_sigma_per_radian), range,
           "rad per √rad turned", "rotation noise from turning");
    s.real("rotation_sigma_per_metre", density(&OdometryNoise::rotation_sigma_per_metre), range,
           "rad per √m travelled", "rotation noise from driving");
    s.real("rotation_sigma_per_second", density(&OdometryNoise::rotation_sigma_per_second), range,
           "rad per √s", "rotation noise over time");
    s.real("max_gap", &O::max_gap_s, ParamRange::closed(0.0, 1e9), "s",
           "an interval spanning a longer gap between samples is answered never (0: no limit)");
    s.real("pose_period", &O::pose_period_s, ParamRange::closed(0.0, 1e9), "s",
           "also create a pose every this many seconds of odometry (0: off)");
  });
}

Result<OdometryOptions> OdometryPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(schema(), p);
}

Result<std::unique_ptr<OdometryPlugin>> OdometryPlugin::create(std::string name,
                                                               const OdometryOptions& options) {
  if (Status s = options.validate(); !s) return s;
  OdometryOptions o = options;
  if (o.frame_sensor.empty() && !o.sensors.empty()) o.frame_sensor = o.sensors.front();
  std::unique_ptr<OdometryPlugin> plugin(new OdometryPlugin(std::move(name), o));
  if (!options.file.empty()) {
    if (Status s = plugin->loadFile(); !s) return s;
  }
  return plugin;
}

Status OdometryPlugin::loadFile() {
  const std::filesystem::path& file = options_.file;
  if (file.extension() != ".csv") {
    return Status::Error("odometry '" + name_ + "': file '" + file.string() +
                         "' must be a .csv log with a header line (t,x,y,theta ...)");
  }
  CsvLogOptions o;
  o.folder = file.parent_path().empty() ? std::filesystem::path(".") : file.parent_path();
  o.sensors = {file.stem().string()};
  auto reader = CsvLogReader::open(o);
  if (!reader.ok()) return Status::Error("odometry '" + name_ + "': " + reader.error());
  while (true) {
    auto e = (*reader)->next();
    if (!e.ok()) return Status::Error("odometry '" + name_ + "': " + e.error());
    if (!e->has_value()) break;
    const core::Element& element = **e;
    const auto record = element.rawAs<io::NumericRecord>();
    if (!record)
      return Status::Error("odometry '" + name_ + "': " + detail::locationOf(element) +
                           ": no data");
    if (Status s = addRecord(element.stamp, *record); !s) {
      return Status::Error(detail::locationOf(element) + ": " + s.message());
    }
  }
  complete_ = true;
  return Status::Ok();
}

Status OdometryPlugin::start(core::MapperContext& context) {
  context_ = &context;
  dimension_ = context.options().dimension;
  if (complete_ && options_.pose_period_s > 0.0) {
    // File mode: every sample is known, so the keyframes are too.
    std::vector<Timestamp> stamps;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const Sample& s : samples_) stamps.push_back(s.t);
    }
    for (Timestamp t : stamps) maybeCreatePose(t);
  }
  return Status::Ok();
}

Status OdometryPlugin::process(const core::Element& element) {
  const auto record = element.rawAs<io::NumericRecord>();
  if (!record) {
    return Status::Error("odometry '" + name_ + "': element " + std::to_string(element.id) +
                         " of sensor '" + element.sensor + "' (" + detail::locationOf(element) +
                         ") has no numeric record (expected csv_log data)");
  }
  if (Status s = addRecord(element.stamp, *record); !s) {
    return Status::Error(detail::locationOf(element) + ": " + s.message());
  }
  maybeCreatePose(element.stamp);
  return Status::Ok();
}

void OdometryPlugin::maybeCreatePose(Timestamp t) {
  if (options_.pose_period_s <= 0.0 || context_ == nullptr) return;
  // 1 ns slack: periods in seconds rarely land exactly on integer nanoseconds.
  if (last_pose_time_ && core::secondsBetween(*last_pose_time_, t) < options_.pose_period_s - 1e-9)
    return;
  last_pose_time_ = t;
  context_->getSymbolAtTime(t);  // outside mutex_: the mapper calls relativePose()
}

Status OdometryPlugin::addRecord(Timestamp t, const io::NumericRecord& r) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (resolved_input_ == Input::kAuto) {
    const bool pose3 = r.has("x") && r.has("y") && r.has("z") && r.has("qx") && r.has("qy") &&
                       r.has("qz") && r.has("qw");
    const bool pose2 = r.has("x") && r.has("y") && (r.has("theta") || r.has("yaw"));
    const bool vel3 =
        r.has("vx") && r.has("vy") && r.has("vz") && r.has("wx") && r.has("wy") && r.has("wz");
    const bool vel2 = r.has("v") && r.has("omega");
    const bool want_pose = options_.input != Input::kVelocity;
    const bool want_vel = options_.input != Input::kPose;
    if (want_pose && (pose3 || pose2)) {
      resolved_input_ = Input::kPose;
      log_dimension_ = pose3 ? 3 : 2;
    } else if (want_vel && (vel3 || vel2)) {
      resolved_input_ = Input::kVelocity;
      log_dimension_ = vel3 ? 3 : 2;
    } else {
      std::string have;
      for (const auto& c : r.columns()) have += (have.empty() ? "" : ",") + c;
      return Status::Error(std::string("odometry '") + name_ + "' (input " +
                           core::enumName(kInputNames, options_.input) +
                           "): needs columns x,y,theta | x,y,z,qx,qy,qz,qw | v,omega | "
                           "vx,vy,vz,wx,wy,wz; the log has t," +
                           have);
    }
  }
  if (resolved_input_ == Input::kPose) {
    if (log_dimension_ == 3) {
      const Eigen::Quaterniond q(*r.get("qw"), *r.get("qx"), *r.get("qy"), *r.get("qz"));
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        return Status::Error("odometry: quaternion norm " + std::to_string(q.norm()) + " is not 1");
      }
      return addPoseLocked(t, Pose3(q, Eigen::Vector3d(*r.get("x"), *r.get("y"), *r.get("z"))));
    }
    const double theta = r.has("theta") ? *r.get("theta") : *r.get("yaw");
    return addPoseLocked(t, core::liftToPose3(Pose2(*r.get("x"), *r.get("y"), theta)));
  }
  Eigen::Vector3d linear, angular;
  if (log_dimension_ == 3) {
    linear = Eigen::Vector3d(*r.get("vx"), *r.get("vy"), *r.get("vz"));
    angular = Eigen::Vector3d(*r.get("wx"), *r.get("wy"), *r.get("wz"));
  } else {
    linear = Eigen::Vector3d(*r.get("v"), 0.0, 0.0);
    angular = Eigen::Vector3d(0.0, 0.0, *r.get("omega"));
  }
  if (last_twist_ && t <= last_twist_->t) {
    return Status::Error("odometry: sample at " + t.toString() + " s is not after the previous (" +
                         last_twist_->t.toString() + " s)");
  }
  if (!last_twist_) {
    if (Status s = addPoseLocked(t, Pose3()); !s) return s;  // the odometry origin
  } else {
    // Zero-order hold: the previous sample's twist acts until this sample.
    const double dt = core::secondsBetween(last_twist_->t, t);
    core::Pose3::Tangent xi;
    xi << last_twist_->linear * dt, last_twist_->angular * dt;
    if (Status s = addPoseLocked(t, samples_.back().pose * Pose3::Exp(xi)); !s) return s;
  }
  last_twist_ = Twist{t, linear, angular};
  return Status::Ok();
}

Status OdometryPlugin::addPose(Timestamp t, const Pose3& T_odom_sensor) {
  std::lock_guard<std::mutex> lock(mutex_);
  return addPoseLocked(t, T_odom_sensor);
}

Status OdometryPlugin::addTwist(Timestamp t, const Eigen::Vector3d& linear,
                                const Eigen::Vector3d& angular) {
  std::vector<double> values{linear.x(),  linear.y(),  linear.z(),
                             angular.x(), angular.y(), angular.z()};
  static const io::NumericRecord::Columns kColumns =
      std::make_shared<const std::vector<std::string>>(
          std::vector<std::string>{"vx", "vy", "vz", "wx", "wy", "wz"});
  return addRecord(t, io::NumericRecord(kColumns, std::move(values)));
}

Status OdometryPlugin::addPoseLocked(Timestamp t, const Pose3& pose) {
  Sample s{t, pose, 0.0, 0.0};
  if (!samples_.empty()) {
    const Sample& prev = samples_.back();
    if (t <= prev.t) {
      return Status::Error("odometry: sample at " + t.toString() +
                           " s is not after the previous (" + prev.t.toString() + " s)");
    }
    const Pose3 delta = prev.pose.between(pose);
    s.distance = prev.distance + delta.translation().norm();
    s.rotation = prev.rotation + core::rotationAngle(delta.rotation());
  }
  samples_.push_back(s);
  return Status::Ok();
}

void OdometryPlugin::forgetBefore(Timestamp t) {
  constexpr std::size_t kMinBulk = 1024;
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.size() < 2 || t <= samples_.front().t) return;
  // An interval starting at t interpolates from the last sample at or before it.
  const std::size_t keep_from = lowerSample(t);
  if (keep_from < kMinBulk || 2 * keep_from < samples_.size()) return;
  samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(keep_from));
}

std::size_t OdometryPlugin::numSamples() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return samples_.size();
}

std::size_t OdometryPlugin::lowerSample(Timestamp t) const {
  auto it = std::upper_bound(samples_.begin(), samples_.end(), t,
                             [](Timestamp a, const Sample& s) { return a < s.t; });
  return static_cast<std::size_t>(it - samples_.begin()) - 1;
}

OdometryPlugin::Sample OdometryPlugin::sampleAt(Timestamp t) const {
  const std::size_t i = lowerSample(t);
  const Sample& a = samples_[i];
  if (a.t == t || i + 1 == samples_.size()) return a;
  const Sample& b = samples_[i + 1];
  const double alpha = static_cast<double>(core::nanosecondsBetween(a.t, t)) /
                       static_cast<double>(core::nanosecondsBetween(a.t, b.t));
  Sample s;
  s.t = t;
  s.pose = core::interpolate(a.t, a.pose, b.t, b.pose, t);
  s.distance = a.distance + alpha * (b.distance - a.distance);
  s.rotation = a.rotation + alpha * (b.rotation - a.rotation);
  return s;
}

std::optional<Pose3> OdometryPlugin::poseAt(Timestamp t) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty() || t < samples_.front().t || t > samples_.back().t) return std::nullopt;
  return sampleAt(t).pose;
}

std::optional<RelativeMotion> OdometryPlugin::bracket(Timestamp t0, Timestamp t1, Sample* s0,
                                                      Sample* s1) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const RelativeMotion past_the_end =
      complete_ ? RelativeMotion::never() : RelativeMotion::notYetAvailable();
  if (samples_.empty()) return past_the_end;
  if (t1 <= t0 || t0 < samples_.front().t) return RelativeMotion::never();
  if (t1 > samples_.back().t) return past_the_end;
  if (options_.max_gap_s > 0.0) {
    const auto max_gap = static_cast<std::int64_t>(std::llround(options_.max_gap_s * 1e9));
    for (std::size_t k = lowerSample(t0); k + 1 < samples_.size() && samples_[k].t < t1; ++k) {
      if (core::nanosecondsBetween(samples_[k].t, samples_[k + 1].t) > max_gap) {
        return RelativeMotion::never();
      }
    }
  }
  *s0 = sampleAt(t0);
  *s1 = sampleAt(t1);
  return std::nullopt;
}

bool OdometryPlugin::hasExtrinsic() const {
  return context_ != nullptr && !options_.frame_sensor.empty() &&
         context_->sensorFrames().contains(options_.frame_sensor);
}

RelativeMotion OdometryPlugin::answer2(const Pose3& T_s0_s1, double var_t, double var_r,
                                       Timestamp t0, Timestamp t1) const {
  Pose2 T = planar(T_s0_s1);
  Eigen::Matrix3d cov = Eigen::Vector3d(var_t, var_t, var_r).asDiagonal();
  if (hasExtrinsic()) {
    Pose2 T_bs;
    if (!sensorMotionInBase(context_->sensorFrames(), options_.frame_sensor, t0, t1, &T, &T_bs)) {
      return RelativeMotion::never();
    }
    // A right perturbation of the sensor motion maps through the adjoint
    // of T_base_sensor (conjugation), so the covariance does too.
    const Eigen::Matrix3d ad = T_bs.Adjoint();
    cov = ad * cov * ad.transpose();
  }
  return RelativeMotion::available(T, cov);
}

RelativeMotion OdometryPlugin::answer3(const Pose3& T_s0_s1, double var_t, double var_r,
                                       Timestamp t0, Timestamp t1) const {
  Pose3 T = T_s0_s1;
  Eigen::Matrix<double, 6, 6> cov = Eigen::Matrix<double, 6, 6>::Zero();
  cov.diagonal() << var_t, var_t, var_t, var_r / 4.0, var_r / 4.0, var_r / 4.0;
  if (hasExtrinsic()) {
    Pose3 T_bs;
    if (!sensorMotionInBase(context_->sensorFrames(), options_.frame_sensor, t0, t1, &T, &T_bs)) {
      return RelativeMotion::never();
    }
    // In tangent units (rotation vector = 2 x quaternion-vector error), through
    // the adjoint, and back.
    Eigen::Matrix<double, 6, 1> scale;
    scale << 1, 1, 1, 2, 2, 2;
    const Eigen::Matrix<double, 6, 6> S = scale.asDiagonal();
    const Eigen::Matrix<double, 6, 6> S_inv = scale.cwiseInverse().asDiagonal();
    const Eigen::Matrix<double, 6, 6> ad = T_bs.Adjoint();
    cov = S_inv * ad * S * cov * S * ad.transpose() * S_inv;
    cov = 0.5 * (cov + cov.transpose());
  }
  return RelativeMotion::available(T, cov);
}

RelativeMotion OdometryPlugin::relativePose(Timestamp t0, Timestamp t1) const {
  Sample s0, s1;
  if (auto early = bracket(t0, t1, &s0, &s1)) return *early;
  // The random-walk variances of the interval (see the header).
  const OdometryNoise& n = options_.noise;
  const double d = s1.distance - s0.distance;
  const double a = s1.rotation - s0.rotation;
  const double dt = core::secondsBetween(t0, t1);
  const double var_t = std::max(
      kMinVariance, n.translation_sigma_per_metre * n.translation_sigma_per_metre * d +
                        n.translation_sigma_per_second * n.translation_sigma_per_second * dt);
  const double var_r =
      std::max(kMinVariance, n.rotation_sigma_per_radian * n.rotation_sigma_per_radian * a +
                                 n.rotation_sigma_per_metre * n.rotation_sigma_per_metre * d +
                                 n.rotation_sigma_per_second * n.rotation_sigma_per_second * dt);
  const Pose3 T_s0_s1 = s0.pose.between(s1.pose);
  const int dim = dimension_ != 0 ? dimension_ : log_dimension_;
  return dim == 2 ? answer2(T_s0_s1, var_t, var_r, t0, t1) : answer3(T_s0_s1, var_t, var_r, t0, t1);
}

Status registerOdometryPlugin(core::PluginRegistry& registry) {
  return detail::registerPose<OdometryPlugin>(registry, "odometry");
}

}  // namespace omnimapper::plugins
