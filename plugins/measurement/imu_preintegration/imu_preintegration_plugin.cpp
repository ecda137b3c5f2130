#include "omnimapper/plugins/imu_preintegration_plugin.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "omnimapper/core/base/logger.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/graph/imu_factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/graph/prior_factor.h"
#include "omnimapper/plugins/euroc_reader.h"
#include "plugin_params.h"

namespace omnimapper::plugins {

using core::Key;
using core::RelativeMotion;
using core::Status;
using core::Timestamp;
template <typename T>
using Result = core::Result<T>;

namespace {

using O = ImuPreintegrationPluginOptions;

std::string vectorText(const Eigen::Vector3d& v) {
  return "[" + core::formatNumber(v.x()) + ", " + core::formatNumber(v.y()) + ", " +
         core::formatNumber(v.z()) + "]";
}

// `gravity`: 3 finite numbers, m/s^2, world frame.
core::ParamSchema<O>::Custom gravityParam() {
  core::ParamSchema<O>::Custom spec;
  spec.type = "list of 3 numbers";
  spec.unit = "m/s^2";
  spec.range = "finite, norm in [1, 100]";
  spec.default_of = [](const O& o) { return vectorText(o.imu.gravity); };
  spec.read = [](const core::ParameterMap& p, const std::string& key, O& o) {
    auto v = p.getVector(key);
    if (!v.ok()) return v.status();
    if (v->size() != 3) {
      return Status::Error(p.describeKey(key) + ": expected 3 numbers (x, y, z) in m/s^2, got " +
                           std::to_string(v->size()));
    }
    const Eigen::Vector3d g((*v)[0], (*v)[1], (*v)[2]);
    if (!g.allFinite() || g.norm() < 1.0 || g.norm() > 100.0) {
      return Status::Error(p.describeKey(key) +
                           ": expected a finite gravity vector of norm 1 to 100 m/s^2");
    }
    o.imu.gravity = g;
    return Status::Ok();
  };
  return spec;
}

// The world-frame rotation of the IMU that maps the mean accelerometer
// reading of a resting IMU onto -g (it reads R^T (0 - g), imu_preintegration.h):
// the smallest such rotation, i.e. roll and pitch with no yaw added.
Eigen::Quaterniond gravityAligned(const Eigen::Vector3d& mean_accel, const Eigen::Vector3d& g) {
  return Eigen::Quaterniond::FromTwoVectors(mean_accel, -g).normalized();
}

}  // namespace

core::ImuPreintegrationOptions ImuPreintegrationPluginOptions::effectiveImu() const {
  core::ImuPreintegrationOptions o = imu;
  o.gyro_noise_density *= noise_inflation;
  o.accel_noise_density *= noise_inflation;
  return o;
}

const core::ParamSchema<O>& ImuPreintegrationPlugin::schema() {
  using core::ParamRange;
  return detail::schemaOnce<O>("imu_preintegration", [](core::ParamSchema<O>& s) {
    s.names("sensors", &O::sensors, "the IMU sensor id (reserved: set from `sensors`)");
    s.real(
        "gyro_noise_density", [](O& o) -> double& { return o.imu.gyro_noise_density; },
        ParamRange::openLow(0.0, 1.0), "rad/s/sqrt(Hz)",
        "gyro white noise sigma_g (default: EuRoC ADIS16448 datasheet)");
    s.real(
        "accel_noise_density", [](O& o) -> double& { return o.imu.accel_noise_density; },
        ParamRange::openLow(0.0, 10.0), "m/s^2/sqrt(Hz)",
        "accelerometer white noise sigma_a (default: EuRoC ADIS16448 datasheet)");
    s.real(
        "gyro_random_walk", [](O& o) -> double& { return o.imu.gyro_random_walk; },
        ParamRange::openLow(0.0, 1.0), "rad/s^2/sqrt(Hz)", "gyro bias random walk sigma_bg");
    s.real(
        "accel_random_walk", [](O& o) -> double& { return o.imu.accel_random_walk; },
        ParamRange::openLow(0.0, 10.0), "m/s^3/sqrt(Hz)",
        "accelerometer bias random walk sigma_ba");
    s.real("noise_inflation", &O::noise_inflation, ParamRange::closed(0.01, 1000.0), "",
           "factor on both white-noise densities (docs/imu.md: 10 for EuRoC)");
    s.custom("gravity", gravityParam(), "gravity in the world frame");
    s.real("max_gap", &O::max_gap_s, ParamRange::openLow(0.0, 1e3), "s",
           "an interval with a longer gap between samples is not preintegrated");
    s.choice("error_policy", &O::error_policy,
             std::vector<std::pair<std::string, O::Policy>>{{"fail", O::Policy::kFail},
                                                            {"skip", O::Policy::kSkip}},
             "bad samples (NaN, unsorted, saturated): error or drop and count");
    s.real("gyro_saturation", &O::gyro_saturation, ParamRange::closed(0.0, 1e6), "rad/s",
           "per-axis limit of abs(w), a sample at or beyond is bad; 0: no check");
    s.real("accel_saturation", &O::accel_saturation, ParamRange::closed(0.0, 1e6), "m/s^2",
           "per-axis limit of abs(a), a sample at or beyond is bad; 0: no check");
    s.choice("initial_state", &O::init,
             std::vector<std::pair<std::string, O::Init>>{{"static", O::Init::kStatic},
                                                          {"ground_truth", O::Init::kGroundTruth}},
             "first cluster: gravity alignment at rest, or from `ground_truth`");
    s.real("static_window", &O::static_window_s, ParamRange::openLow(0.0, 60.0), "s",
           "samples from the first pose averaged for gravity alignment (static)");
    s.path("ground_truth", &O::ground_truth,
           "ASL/EuRoC state CSV (t, p, q wxyz, v, b_w, b_a) for initial_state ground_truth");
    s.real("ground_truth_tolerance", &O::ground_truth_tolerance_s, ParamRange::openLow(0.0, 10.0),
           "s", "largest distance to the nearest ground-truth row");
    s.real("initial_gyro_bias_sigma", &O::initial_gyro_bias_sigma, ParamRange::openLow(0.0, 1e6),
           "rad/s", "prior sigma of the first gyro bias");
    s.real("initial_accel_bias_sigma", &O::initial_accel_bias_sigma, ParamRange::openLow(0.0, 1e6),
           "m/s^2", "prior sigma of the first accelerometer bias");
    s.real("initial_velocity_sigma", &O::initial_velocity_sigma, ParamRange::openLow(0.0, 1e6),
           "m/s", "prior sigma of the first velocity");
    s.real("initial_position_sigma", &O::initial_position_sigma, ParamRange::closed(0.0, 1e6), "m",
           "prior sigma of the first pose's position; 0 (with rotation 0): no pose prior");
    s.real("initial_rotation_sigma", &O::initial_rotation_sigma, ParamRange::closed(0.0, 1e6),
           "rad", "prior sigma of the first pose's rotation; 0 (with position 0): no pose prior");
    s.real("pose_period", &O::pose_period_s, ParamRange::closed(0.0, 1e6), "s",
           "ask the mapper for a pose every this many seconds of samples; 0: never");
    s.real("buffer", &O::buffer_s, ParamRange::closed(1.0, 1e6), "s",
           "samples kept behind the newest (intervals are integrated from them)");
  });
}

Status ImuPreintegrationPluginOptions::validate() const {
  if (sensors.size() != 1) {
    return Status::Error("imu_preintegration: expected exactly one IMU sensor in `sensors`, got " +
                         std::to_string(sensors.size()));
  }
  if (Status s = ImuPreintegrationPlugin::schema().check(*this); !s) return s;
  if (Status s = effectiveImu().validate(); !s)
    return Status::Error("imu_preintegration: " + s.message());
  if (init == Init::kGroundTruth && ground_truth.empty()) {
    return Status::Error(
        "imu_preintegration: initial_state ground_truth needs `ground_truth` (a state CSV)");
  }
  if ((initial_position_sigma > 0.0) != (initial_rotation_sigma > 0.0)) {
    return Status::Error(
        "imu_preintegration: initial_position_sigma and initial_rotation_sigma must both be > 0 "
        "(a pose prior) or both 0");
  }
  return Status::Ok();
}

Result<O> ImuPreintegrationPlugin::optionsFrom(const core::ParameterMap& p) {
  return detail::readOptions(schema(), p);
}

Result<std::unique_ptr<ImuPreintegrationPlugin>> ImuPreintegrationPlugin::create(
    std::string name, const Options& options) {
  if (Status s = options.validate(); !s) return s;
  std::unique_ptr<ImuPreintegrationPlugin> p(new ImuPreintegrationPlugin(std::move(name), options));
  p->imu_ = options.effectiveImu();
  if (options.init == Options::Init::kGroundTruth) {
    auto gt = readEurocGroundTruth(options.ground_truth);
    if (!gt.ok()) return Status::Error("imu_preintegration '" + p->name_ + "': " + gt.error());
    if (gt->empty()) {
      return Status::Error("imu_preintegration '" + p->name_ +
                           "': " + options.ground_truth.string() + " holds no ground-truth row");
    }
    for (const EurocGroundTruthState& g : *gt) {
      p->ground_truth_.push_back(
          {g.stamp, State{core::NavState{g.T_world_body, g.velocity}, g.bias}});
    }
  }
  return p;
}

Status ImuPreintegrationPlugin::start(core::MapperContext& context) {
  if (context.options().dimension != 3) {
    return Status::Error("imu_preintegration '" + name_ +
                         "': needs a 3D map (mapper.dimension: 3)");
  }
  const std::string& sensor = options_.sensors.front();
  if (context.sensorFrames().contains(sensor)) {
    auto T = context.sensorFrames().T_base_sensor3(sensor, Timestamp());
    if (!T.ok()) return Status::Error("imu_preintegration '" + name_ + "': " + T.error());
    imu_.T_body_imu = *T;
  }
  context_ = &context;
  return Status::Ok();
}

Status ImuPreintegrationPlugin::process(const core::Element& element) {
  if (context_ == nullptr) {
    return Status::Error("imu_preintegration '" + name_ + "': process() before start()");
  }
  const std::string at = detail::locationOf(element);
  const auto imu = element.rawAs<core::ImuSample>();
  if (!imu || !imu->angular_velocity || !imu->linear_acceleration) {
    const Status bad = Status::Error(at + ": imu_preintegration '" + name_ +
                                     "': expected an IMU sample with angular velocity and "
                                     "linear acceleration");
    if (options_.error_policy == Options::Policy::kFail) return bad;
    std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.skipped;
    return Status::Ok();
  }
  return addSample(element.stamp, *imu->angular_velocity, *imu->linear_acceleration, at);
}

Status ImuPreintegrationPlugin::addSample(Timestamp t, const Eigen::Vector3d& gyro,
                                          const Eigen::Vector3d& accel, const std::string& where) {
  bool want_pose = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::string what;
    if (!gyro.allFinite() || !accel.allFinite()) {
      what = "a non-finite value (expected finite rad/s and m/s^2)";
    } else if (last_stamp_ && !(*last_stamp_ < t)) {
      what = "stamp " + t.toString() + " s is not after the previous sample's " +
             last_stamp_->toString() + " s";
    } else if (options_.gyro_saturation > 0.0 &&
               gyro.cwiseAbs().maxCoeff() >= options_.gyro_saturation) {
      what = "gyro saturated (|w| >= gyro_saturation " +
             core::formatNumber(options_.gyro_saturation) + " rad/s)";
    } else if (options_.accel_saturation > 0.0 &&
               accel.cwiseAbs().maxCoeff() >= options_.accel_saturation) {
      what = "accelerometer saturated (|a| >= accel_saturation " +
             core::formatNumber(options_.accel_saturation) + " m/s^2)";
    }
    if (!what.empty()) {
      if (options_.error_policy == Options::Policy::kFail) {
        return Status::Error(where + ": imu_preintegration '" + name_ + "': " + what);
      }
      ++stats_.skipped;
      return Status::Ok();
    }
    if (last_stamp_) {
      stats_.max_gap_s = std::max(stats_.max_gap_s, core::secondsBetween(*last_stamp_, t));
    }
    samples_.push_back({t, gyro, accel});
    last_stamp_ = t;
    ++stats_.samples;
    while (samples_.size() > 2 && core::secondsBetween(samples_.front().t, t) > options_.buffer_s) {
      samples_.pop_front();
    }
    if (options_.pose_period_s > 0.0 &&
        (!last_pose_ || core::secondsBetween(*last_pose_, t) >= options_.pose_period_s)) {
      last_pose_ = t;
      want_pose = true;
    }
  }
  // Outside mutex_: the Mapper may call relativePose() from getSymbolAtTime.
  if (want_pose && context_ != nullptr) context_->getSymbolAtTime(t);
  return Status::Ok();
}

RelativeMotion ImuPreintegrationPlugin::relativePose(Timestamp, Timestamp) const {
  return RelativeMotion::never();
}

std::optional<ImuPreintegrationPlugin::State> ImuPreintegrationPlugin::groundTruthStateAt(
    Timestamp t0, std::string* error) const {
  auto it = std::lower_bound(ground_truth_.begin(), ground_truth_.end(), t0,
                             [](const auto& g, Timestamp t) { return g.first < t; });
  const std::pair<Timestamp, State>* best = nullptr;
  double best_d = 0.0;
  for (auto c : {it, it == ground_truth_.begin() ? ground_truth_.end() : std::prev(it)}) {
    if (c == ground_truth_.end()) continue;
    const double d = std::abs(core::secondsBetween(c->first, t0));
    if (best == nullptr || d < best_d) {
      best = &*c;
      best_d = d;
    }
  }
  if (best == nullptr || best_d > options_.ground_truth_tolerance_s) {
    *error = "no ground-truth row within " + core::formatNumber(options_.ground_truth_tolerance_s) +
             " s of the first pose at " + t0.toString() + " s";
    return std::nullopt;
  }
  return best->second;
}

std::optional<ImuPreintegrationPlugin::State> ImuPreintegrationPlugin::staticStateLocked(
    Timestamp t0, const core::Pose3& T_world_b0, std::string* error) const {
  // The mean of the samples in [t0, t0 + window] (the IMU at rest).
  const Timestamp end(t0.nanoseconds() + std::llround(options_.static_window_s * 1e9));
  if (!last_stamp_ || *last_stamp_ < end) return std::nullopt;
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero(), accel = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Sample& s : samples_) {
    if (s.t < t0 || end < s.t) continue;
    gyro += s.gyro;
    accel += s.accel;
    ++n;
  }
  if (n == 0 || accel.norm() < 1e-6) {
    *error = "no usable samples in the static window from " + t0.toString() + " s";
    return std::nullopt;
  }
  gyro /= n;
  accel /= n;
  // R_world_imu from gravity, then R_world_body = R_world_imu R_body_imu^T.
  // Yaw is unobservable at rest: the Mapper's value is kept.
  const Eigen::Quaterniond R_wi = gravityAligned(accel, imu_.gravity);
  const Eigen::Quaterniond R_wb_tilt = R_wi * imu_.T_body_imu.rotation().conjugate();
  // Keep the heading of the Mapper's value: remove its yaw difference.
  const Eigen::Matrix3d Rm = T_world_b0.rotation().toRotationMatrix();
  const Eigen::Matrix3d Rt = R_wb_tilt.toRotationMatrix();
  const double yaw = std::atan2(Rm(1, 0), Rm(0, 0)) - std::atan2(Rt(1, 0), Rt(0, 0));
  const Eigen::Quaterniond R_wb =
      Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * R_wb_tilt;
  State s;
  s.nav.T_world_body = core::Pose3(R_wb, T_world_b0.translation());
  s.nav.velocity.setZero();
  s.bias.gyro = gyro;
  s.bias.accel.setZero();  // not separable from tilt at rest
  return s;
}

ImuPreintegrationPlugin::SampleIt ImuPreintegrationPlugin::firstSampleLocked(Timestamp t0) const {
  // The last sample at or before t0; exists when samples_.front().t <= t0.
  return std::prev(std::upper_bound(samples_.begin(), samples_.end(), t0,
                                    [](Timestamp t, const Sample& s) { return t < s.t; }));
}

bool ImuPreintegrationPlugin::gapBeforeLocked(SampleIt first, Timestamp t1) const {
  for (auto it = first; it != samples_.end() && it->t < t1; ++it) {
    auto next = std::next(it);
    if (next == samples_.end()) break;
    if (core::secondsBetween(it->t, next->t) > options_.max_gap_s) return true;
  }
  return false;
}

std::optional<ImuPreintegrationPlugin::LinkStart> ImuPreintegrationPlugin::linkStartLocked(
    Timestamp t0, Key k0, const ClusterEstimate& estimate, RelativeMotion* answer) const {
  LinkStart start;
  if (estimate.pose && estimate.velocity && estimate.bias) {
    start.state.nav.T_world_body = estimate.pose->pose3();
    start.state.nav.velocity = estimate.velocity->value();
    start.state.bias = core::ImuBias::fromArray(estimate.bias->data());
    return start;
  }
  if (auto c = cache_.find(k0); c != cache_.end()) {
    start.state = c->second.state;
    return start;
  }
  start.chain_start = true;
  const core::Pose3 pose = estimate.pose ? estimate.pose->pose3() : core::Pose3();
  if (chain_start_) {
    // After a break: the Mapper's pose, zero velocity (unknown, left to the
    // factors: no prior) and the last bias.
    start.state.nav.T_world_body = pose;
    start.state.bias = last_state_ ? last_state_->bias : core::ImuBias();
    return start;
  }
  // The run's first chain: the configured initial state.
  std::string error;
  std::optional<State> init = options_.init == Options::Init::kGroundTruth
                                  ? groundTruthStateAt(t0, &error)
                                  : staticStateLocked(t0, pose, &error);
  if (!init) {
    if (error.empty()) {
      *answer = RelativeMotion::notYetAvailable();  // static window not covered yet
    } else {
      core::namedLogger("imu")->error("imu_preintegration '{}': {}", name_, error);
      *answer = RelativeMotion::never();
    }
    return std::nullopt;
  }
  start.state = *init;
  start.pose_known = true;
  return start;
}

std::optional<core::PreintegratedImu> ImuPreintegrationPlugin::integrateLocked(
    SampleIt first, Timestamp t0, Timestamp t1, const core::ImuBias& bias) const {
  // Forster eq. 33-35 via PreintegratedImu; zero-order hold, the straddling
  // samples cut at t0 and t1 so two halves integrate exactly the whole.
  core::PreintegratedImu pim(imu_, bias);
  for (auto it = first; it != samples_.end() && it->t < t1; ++it) {
    auto next = std::next(it);
    const Timestamp a = std::max(it->t, t0);
    const Timestamp b = next == samples_.end() ? t1 : std::min(next->t, t1);
    const double dt = core::secondsBetween(a, b);
    if (dt <= 0.0) continue;
    if (Status s = pim.integrate(it->gyro, it->accel, dt); !s) {
      core::namedLogger("imu")->error("imu_preintegration '{}': {}", name_, s.message());
      return std::nullopt;
    }
  }
  return pim;
}

void ImuPreintegrationPlugin::rememberChainStartLocked(Timestamp t0, Key k0, const LinkStart& start,
                                                       RelativeMotion& m) const {
  // Its priors are remembered by time, so a re-ask of the link from there (a
  // pose spliced into that interval removes the old link's factors) adds
  // them again.
  ChainPriors priors;
  priors.state = start.state;
  priors.first = !chain_start_;
  chain_priors_[t0] = priors;
  if (priors.first) {
    chain_start_ = t0;
    if (start.pose_known) m.T_world_b0 = core::Variable::fromPose3(start.state.nav.T_world_body);
  }
  cache_[k0] = CachedState{t0, start.state};
  ++stats_.chains;
}

RelativeMotion ImuPreintegrationPlugin::link(Timestamp t0, Key k0, Timestamp t1, Key k1) const {
  if (context_ == nullptr || !(t0 < t1)) return RelativeMotion::never();
  const Key v0 = core::V(k0.index()), b0 = core::B(k0.index());
  const Key v1 = core::V(k1.index()), b1 = core::B(k1.index());

  // The Mapper's current values (outside mutex_: estimate() takes its lock).
  // V(a) has an estimate once a snapshot holds it; the pose's of the same
  // snapshot then go with it.
  const ClusterEstimate estimate{context_->estimate(k0), context_->estimate(v0),
                                 context_->estimate(b0)};

  std::lock_guard<std::mutex> lock(mutex_);
  if (samples_.empty() || t0 < samples_.front().t) return RelativeMotion::never();
  if (*last_stamp_ < t1) return RelativeMotion::notYetAvailable();
  const SampleIt first = firstSampleLocked(t0);
  if (gapBeforeLocked(first, t1)) {
    ++stats_.gaps;
    cache_.erase(k1);
    return RelativeMotion::never();
  }
  RelativeMotion answer;
  const std::optional<LinkStart> start = linkStartLocked(t0, k0, estimate, &answer);
  if (!start) return answer;
  const State& s0 = start->state;
  const std::optional<core::PreintegratedImu> pim = integrateLocked(first, t0, t1, s0.bias);
  if (!pim) return RelativeMotion::never();
  auto imu_factor = core::ImuFactor::create(k0, v0, b0, k1, v1, *pim);
  auto walk = core::BiasRandomWalkFactor::create(b0, b1, pim->deltaT(), imu_);
  if (!imu_factor.ok() || !walk.ok()) {
    core::namedLogger("imu")->error("imu_preintegration '{}': {}", name_,
                                    imu_factor.ok() ? walk.error() : imu_factor.error());
    return RelativeMotion::never();
  }

  State s1;
  s1.nav = pim->predict(s0.nav, s0.bias);
  s1.bias = s0.bias;
  RelativeMotion m =
      RelativeMotion::available(s0.nav.T_world_body.inverse() * s1.nav.T_world_body,
                                Eigen::Matrix<double, 6, 6>::Identity());  // unused with factors
  m.factors.push_back(*imu_factor);
  m.factors.push_back(*walk);
  m.variables.push_back({v0, core::Variable::fromVector(s0.nav.velocity), t0});
  m.variables.push_back({b0, core::Variable::fromVector(s0.bias.vector()), t0});
  m.variables.push_back({v1, core::Variable::fromVector(s1.nav.velocity), t1});
  m.variables.push_back({b1, core::Variable::fromVector(s0.bias.vector()), t1});

  if (start->chain_start) rememberChainStartLocked(t0, k0, *start, m);
  if (auto it = chain_priors_.find(t0); it != chain_priors_.end()) {
    addPriorsLocked(it->second, k0, v0, b0, m.factors);
  }
  cache_.emplace(k1, CachedState{t1, s1});  // a committed pose keeps its first prediction
  last_state_ = s1;
  ++stats_.links;
  pruneLocked();
  return m;
}

void ImuPreintegrationPlugin::pruneLocked() const {
  // Without this the two maps grow by one entry per pose for the whole run
  // (about 200 bytes each): flat memory in fixed-lag mode needs them bounded
  // by the sample buffer, like samples_ (issue 12). One pass over at most
  // buffer x pose rate entries per link.
  if (samples_.empty()) return;
  const Timestamp oldest = samples_.front().t;
  for (auto it = cache_.begin(); it != cache_.end();) {
    it = it->second.t < oldest ? cache_.erase(it) : std::next(it);
  }
  chain_priors_.erase(chain_priors_.begin(), chain_priors_.lower_bound(oldest));
}

void ImuPreintegrationPlugin::addPriorsLocked(const ChainPriors& priors, Key x0, Key v0, Key b0,
                                              std::vector<core::FactorPtr>& out) const {
  // Bias on every chain start (the bias varies slowly across a break);
  // velocity and pose only where the initial state is known (the first).
  Eigen::VectorXd bias_sigma(6);
  bias_sigma << Eigen::Vector3d::Constant(options_.initial_gyro_bias_sigma),
      Eigen::Vector3d::Constant(options_.initial_accel_bias_sigma);
  if (auto noise = core::NoiseModel::fromSigmas(bias_sigma); noise.ok()) {
    out.push_back(std::make_shared<core::PriorFactor>(
        b0, core::Variable::fromVector(priors.state.bias.vector()), *noise));
  }
  if (!priors.first) return;
  if (auto noise =
          core::NoiseModel::fromSigmas(Eigen::Vector3d::Constant(options_.initial_velocity_sigma));
      noise.ok()) {
    out.push_back(std::make_shared<core::PriorFactor>(
        v0, core::Variable::fromVector(priors.state.nav.velocity), *noise));
  }
  if (options_.initial_position_sigma > 0.0) {
    Eigen::VectorXd pose_sigma(6);
    pose_sigma << Eigen::Vector3d::Constant(options_.initial_position_sigma),
        Eigen::Vector3d::Constant(options_.initial_rotation_sigma);
    if (auto noise = core::NoiseModel::fromSigmas(pose_sigma); noise.ok()) {
      out.push_back(std::make_shared<core::PriorFactor>(
          x0, core::Variable::fromPose3(priors.state.nav.T_world_body), *noise));
    }
  }
}

ImuPreintegrationStats ImuPreintegrationPlugin::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ImuPreintegrationStats s = stats_;
  s.cached_states = cache_.size() + chain_priors_.size();
  return s;
}

Status registerImuPreintegrationPlugin(core::PluginRegistry& registry) {
  return registry.registerPosePlugin("imu_preintegration",
                                     detail::factoryOf<core::PosePlugin, ImuPreintegrationPlugin>(),
                                     ImuPreintegrationPlugin::schema().table());
}

}  // namespace omnimapper::plugins
