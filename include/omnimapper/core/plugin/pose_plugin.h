// PosePlugin: a continuous pose source (wheel odometry, visual odometry,
// IMU integration, a motion model). The Mapper asks it for the relative
// motion of the base between consecutive pose times so the trajectory is
// always connected (OmniMapper section III-C); it interpolates its own
// high-rate data to the requested stamps.
//
// relativePose(t0, t1) with t0 < t1 (dataset time) answers one of
//   Available(T_b0_b1, covariance)  the base pose at t1 expressed in the base
//                                   frame at t0, with the covariance of the
//                                   between-factor error (see below);
//   NotYetAvailable                 the source's data does not reach t1 yet;
//                                   the Mapper holds the interval back and
//                                   asks again at the next commit (up to
//                                   MapperOptions::max_source_wait_s);
//   Never                           the source cannot cover [t0, t1] (a gap,
//                                   before its first sample, sensor absent).
// Several sources may answer Available for the same interval; each adds its
// own between factor. When all answer Never, the Mapper's null motion model
// adds a weak identity factor.
//
// Covariance layout = the BetweenPose2/3Factor error: 2D (x, y, theta) in
// metres and radians; 3D (x, y, z, then the quaternion vector part of the
// error rotation, i.e. approximately half the rotation vector), as g2o's
// EDGE_SE3:QUAT. It must be symmetric positive definite; otherwise the answer
// is discarded and counted (MapperStatistics::invalid_source_answers).
// The pose type must match the Mapper's dimension (Pose2 for 2, Pose3 for 3).
//
// Thread-safety: relativePose() is called from the commit thread and from
// any thread that calls getSymbolAtTime (to initialise new poses),
// possibly concurrently with process(); implementations must synchronise.
// It must not call Mapper::commit or finish (deadlock).
//
// process(element) receives the elements of the plugin's own sensors (for
// example odometry messages) on the run-loop thread, in time order.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/mapper/mapper_context.h"

namespace omnimapper::core {

/// One answer of PosePlugin::relativePose.
struct RelativeMotion {
  enum class Kind { kAvailable, kNotYetAvailable, kNever };

  Kind kind = Kind::kNever;
  Variable T_b0_b1;            ///< Pose2 or Pose3, when available
  Eigen::MatrixXd covariance;  ///< 3x3 or 6x6, when available

  static RelativeMotion available(const Pose2& T_b0_b1, const Eigen::Matrix3d& covariance) {
    return {Kind::kAvailable, Variable::fromPose2(T_b0_b1), covariance};
  }
  static RelativeMotion available(const Pose3& T_b0_b1,
                                  const Eigen::Matrix<double, 6, 6>& covariance) {
    return {Kind::kAvailable, Variable::fromPose3(T_b0_b1), covariance};
  }
  static RelativeMotion notYetAvailable() { return {Kind::kNotYetAvailable, {}, {}}; }
  static RelativeMotion never() { return {Kind::kNever, {}, {}}; }
  bool isAvailable() const { return kind == Kind::kAvailable; }
};

class PosePlugin {
 public:
  virtual ~PosePlugin() = default;

  /// Instance name from the config; the plugin name on its factors.
  virtual std::string name() const = 0;
  /// Sensor ids whose elements process() receives (may be empty).
  virtual std::vector<std::string> sensors() const { return {}; }

  /// Called once before the first element; keep the context if needed (it
  /// outlives the run; see mapper_context.h).
  virtual Status start(MapperContext& /*context*/) { return Status::Ok(); }
  virtual Status process(const Element& /*element*/) { return Status::Ok(); }
  /// See the file comment. Requires t0 < t1.
  virtual RelativeMotion relativePose(Timestamp t0, Timestamp t1) const = 0;
  /// A hint from a Mapper with bounded history: relativePose() will not be
  /// asked about an interval starting before `t` any more (that part of the
  /// trajectory has retired), so a plugin may drop what it keeps for it and
  /// hold constant memory on unbounded runs. Called on the commit thread,
  /// with no Mapper lock held, with non-decreasing `t`. Default: keeps everything.
  virtual void forgetBefore(Timestamp /*t*/) {}
  virtual void stop() {}
};

}  // namespace omnimapper::core
