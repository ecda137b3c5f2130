#include "pose_ops.h"

#include <cstdlib>

#include "omnimapper/core/graph/between_factor.h"
#include "omnimapper/core/graph/position_factor.h"
#include "omnimapper/core/graph/prior_factor.h"

namespace omnimapper::core::detail {

VariableType poseType(int dimension) {
  return dimension == 2 ? VariableType::pose2() : VariableType::pose3();
}

Variable identityPose(int dimension) {
  return dimension == 2 ? Variable::fromPose2(Pose2()) : Variable::fromPose3(Pose3());
}

Variable composePoses(const Variable& a, const Variable& b) {
  if (a.type().kind == VariableKind::kPose2) return Variable::fromPose2(a.pose2() * b.pose2());
  return Variable::fromPose3(a.pose3() * b.pose3());
}

Variable inversePose(const Variable& a) {
  if (a.type().kind == VariableKind::kPose2) return Variable::fromPose2(a.pose2().inverse());
  return Variable::fromPose3(a.pose3().inverse());
}

Result<NoiseModel> betweenNoise(int dimension, double sigma_translation, double sigma_rotation) {
  if (dimension == 2) {
    return NoiseModel::fromSigmas(
        Eigen::Vector3d(sigma_translation, sigma_translation, sigma_rotation));
  }
  // vec(q) of a small rotation by angle a is (a/2) * axis, so an angle sigma
  // s corresponds to a quaternion-vector sigma s/2.
  Eigen::VectorXd s(6);
  s << Eigen::Vector3d::Constant(sigma_translation),
      Eigen::Vector3d::Constant(0.5 * sigma_rotation);
  return NoiseModel::fromSigmas(s);
}

Result<NoiseModel> priorNoise(int dimension, double sigma_translation, double sigma_rotation) {
  if (dimension == 2) {
    return NoiseModel::fromSigmas(
        Eigen::Vector3d(sigma_translation, sigma_translation, sigma_rotation));
  }
  Eigen::VectorXd s(6);
  s << Eigen::Vector3d::Constant(sigma_translation), Eigen::Vector3d::Constant(sigma_rotation);
  return NoiseModel::fromSigmas(s);
}

FactorPtr makeBetween(Key i, Key j, const Variable& z, const NoiseModel& noise) {
  if (z.type().kind == VariableKind::kPose2) {
    return std::make_shared<BetweenPose2Factor>(i, j, z.pose2(), noise);
  }
  return std::make_shared<BetweenPose3Factor>(i, j, z.pose3(), noise);
}

Eigen::VectorXd measurementOf(const Factor& factor) {
  Eigen::VectorXd v;
  if (const auto* f = dynamic_cast<const BetweenPose2Factor*>(&factor)) {
    v.resize(3);
    f->measurement().toArray(v.data());
  } else if (const auto* f3 = dynamic_cast<const BetweenPose3Factor*>(&factor)) {
    v.resize(7);
    f3->measurement().toArray(v.data());
  } else if (const auto* fv = dynamic_cast<const BetweenVectorFactor*>(&factor)) {
    v = fv->measurement();
  } else if (const auto* p = dynamic_cast<const PriorFactor*>(&factor)) {
    v = p->measurement().value();
  } else if (const auto* g3 = dynamic_cast<const PositionFactor3*>(&factor)) {
    v = g3->measurement();
  } else if (const auto* g2 = dynamic_cast<const PositionFactor2*>(&factor)) {
    v = g2->measurement();
  }
  return v;
}

}  // namespace omnimapper::core::detail
