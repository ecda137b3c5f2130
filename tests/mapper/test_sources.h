// Pose sources and helpers shared by the mapper tests.
#pragma once

#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <string>

#include "omnimapper/core/plugin/output_plugin.h"
#include "omnimapper/core/plugin/pose_plugin.h"

namespace omnimapper::testing {

/// A smooth 3D ground-truth trajectory (helix with varying roll/pitch), T_world_base(t).
inline core::Pose3 groundTruth3(core::Timestamp t) {
  const double s = t.toSeconds();
  const Eigen::Vector3d p(2.0 * std::cos(0.3 * s), 2.0 * std::sin(0.3 * s), 0.1 * s);
  const Eigen::Quaterniond q =
      Eigen::AngleAxisd(0.3 * s + 1.5, Eigen::Vector3d::UnitZ()) *
      Eigen::AngleAxisd(0.1 * std::sin(s), Eigen::Vector3d::UnitY()) *
      Eigen::AngleAxisd(0.05 * std::cos(0.7 * s), Eigen::Vector3d::UnitX());
  return core::Pose3(q, p);
}

/// A planar ground truth, T_world_base(t).
inline core::Pose2 groundTruth2(core::Timestamp t) {
  const double s = t.toSeconds();
  return core::Pose2(3.0 * std::cos(0.2 * s), 3.0 * std::sin(0.2 * s),
                     0.2 * s + 1.57 + 0.1 * std::sin(s));
}

/// Odometry that knows the ground truth exactly: T_b0_b1 = gt(t0)^-1 gt(t1),
/// so split intervals compose exactly. Data is available up to `horizon`
/// (NotYetAvailable beyond) and never before `start` (Never).
class ExactOdometry : public core::PosePlugin {
 public:
  ExactOdometry(std::string name, int dimension, double sigma = 0.01)
      : name_(std::move(name)), dimension_(dimension), sigma_(sigma) {}

  std::string name() const override { return name_; }
  core::RelativeMotion relativePose(core::Timestamp t0, core::Timestamp t1) const override {
    calls_.fetch_add(1);
    if (t0 < core::Timestamp(start_ns_.load())) return core::RelativeMotion::never();
    if (t1 > core::Timestamp(horizon_ns_.load())) return core::RelativeMotion::notYetAvailable();
    if (dimension_ == 2) {
      const Eigen::Matrix3d cov =
          Eigen::Vector3d(sigma_ * sigma_, sigma_ * sigma_, sigma_ * sigma_).asDiagonal();
      return core::RelativeMotion::available(groundTruth2(t0).between(groundTruth2(t1)), cov);
    }
    const Eigen::Matrix<double, 6, 6> cov =
        Eigen::Matrix<double, 6, 1>::Constant(sigma_ * sigma_).asDiagonal();
    return core::RelativeMotion::available(groundTruth3(t0).between(groundTruth3(t1)), cov);
  }

  void setHorizon(core::Timestamp t) { horizon_ns_.store(t.nanoseconds()); }
  void setStart(core::Timestamp t) { start_ns_.store(t.nanoseconds()); }
  std::size_t calls() const { return calls_.load(); }

 private:
  std::string name_;
  int dimension_;
  double sigma_;
  std::atomic<std::int64_t> horizon_ns_{std::numeric_limits<std::int64_t>::max()};
  std::atomic<std::int64_t> start_ns_{std::numeric_limits<std::int64_t>::min()};
  mutable std::atomic<std::size_t> calls_{0};
};

/// A source that never answers (no data at all).
class SilentSource : public core::PosePlugin {
 public:
  std::string name() const override { return "silent"; }
  core::RelativeMotion relativePose(core::Timestamp, core::Timestamp) const override {
    return core::RelativeMotion::never();
  }
};

/// Records the snapshots it receives.
class RecordingOutput : public core::OutputPlugin {
 public:
  explicit RecordingOutput(bool covariances = false) : covariances_(covariances) {}
  std::string name() const override { return "recorder"; }
  bool wantsCovariances() const override { return covariances_; }
  core::Status onUpdate(const core::MapSnapshot& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ++updates;
    last = std::make_shared<core::MapSnapshot>(s);
    return core::Status::Ok();
  }
  core::Status onFinish(const core::MapSnapshot& s) override {
    std::lock_guard<std::mutex> lock(mutex_);
    ++finishes;
    last = std::make_shared<core::MapSnapshot>(s);
    return core::Status::Ok();
  }
  int updates = 0;
  int finishes = 0;
  std::shared_ptr<const core::MapSnapshot> last;

 private:
  bool covariances_;
  std::mutex mutex_;
};

}  // namespace omnimapper::testing
