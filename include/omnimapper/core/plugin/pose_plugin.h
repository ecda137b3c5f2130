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
//
// Sources with more state than the pose (IMU preintegration: velocity and
// bias per pose, the ModuSLAM "vertex cluster") override link(): the Mapper
// calls it (not relativePose) when it joins two consecutive committed poses,
// passing their keys, and the answer may carry the source's own factors and
// the extra variables they use (RelativeMotion::factors / variables). Those
// replace the between factor built from T_b0_b1 and covariance; T_b0_b1 is
// still required (it initialises a newly committed pose). The factors may
// use only the two pose keys and the listed variables; a variable already
// in the graph (the previous link brought it) is not added again, so the
// cluster of a time is created once and shared by the links on both sides.
// Pose splicing removes all of an interval's link factors and asks link()
// for both halves, as for plain sources. Variables stay when their link is
// spliced (the new halves use them).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "omnimapper/core/data/element.h"
#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/key.h"
#include "omnimapper/core/graph/variable.h"
#include "omnimapper/core/mapper/mapper_context.h"

namespace omnimapper::core {

/// A non-pose variable a source's link factors use (see the file comment).
struct LinkVariable {
  Key key;
  Variable initial;
  Timestamp time;  ///< the vertex cluster it belongs to (its pose's stamp)
};

/// One answer of PosePlugin::relativePose or link().
struct RelativeMotion {
  enum class Kind { kAvailable, kNotYetAvailable, kNever };

  Kind kind = Kind::kNever;
  Variable T_b0_b1;            ///< Pose2 or Pose3, when available
  Eigen::MatrixXd covariance;  ///< 3x3 or 6x6, when available (unused with `factors`)
  /// link() only: the source's own factors for the interval, used instead of
  /// the between factor (empty: the between factor of T_b0_b1, covariance).
  std::vector<FactorPtr> factors;
  /// link() only: the variables `factors` use besides the two poses.
  std::vector<LinkVariable> variables;
  /// link() only, optional: the source's value of pose k0 (T_world_base),
  /// for the first link of its chain (an initial state from ground truth or
  /// gravity alignment). The Mapper sets it as k0's estimate and initialises
  /// k1 from it.
  std::optional<Variable> T_world_b0;

  static RelativeMotion available(const Pose2& T_b0_b1, const Eigen::Matrix3d& covariance) {
    return make(Kind::kAvailable, Variable::fromPose2(T_b0_b1), covariance);
  }
  static RelativeMotion available(const Pose3& T_b0_b1,
                                  const Eigen::Matrix<double, 6, 6>& covariance) {
    return make(Kind::kAvailable, Variable::fromPose3(T_b0_b1), covariance);
  }
  static RelativeMotion notYetAvailable() { return make(Kind::kNotYetAvailable, {}, {}); }
  static RelativeMotion never() { return make(Kind::kNever, {}, {}); }
  static RelativeMotion make(Kind kind, Variable T_b0_b1, Eigen::MatrixXd covariance) {
    RelativeMotion m;
    m.kind = kind;
    m.T_b0_b1 = std::move(T_b0_b1);
    m.covariance = std::move(covariance);
    return m;
  }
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
  /// The link between the committed poses k0 at t0 and k1 at t1 (t0 < t1),
  /// asked by the Mapper's commit thread; same thread rules as relativePose.
  /// Default: relativePose(t0, t1). See the file comment for custom factors.
  virtual RelativeMotion link(Timestamp t0, Key /*k0*/, Timestamp t1, Key /*k1*/) const {
    return relativePose(t0, t1);
  }
  /// A hint from a Mapper with bounded history: relativePose() will not be
  /// asked about an interval starting before `t` any more (that part of the
  /// trajectory has retired), so a plugin may drop what it keeps for it and
  /// hold constant memory on unbounded runs. Called on the commit thread,
  /// with no Mapper lock held, with non-decreasing `t`. Default: keeps everything.
  virtual void forgetBefore(Timestamp /*t*/) {}
  virtual void stop() {}
};

}  // namespace omnimapper::core
