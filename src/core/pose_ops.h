// Dimension-generic pose helpers for the Mapper, which stores poses as
// Variables of type Pose2 or Pose3 (MapperOptions::dimension). Private to
// src/core.
#pragma once

#include <Eigen/Core>

#include "omnimapper/core/graph/factor.h"
#include "omnimapper/core/graph/noise_model.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/graph/variable.h"

namespace omnimapper::core::detail {

VariableType poseType(int dimension);
Variable identityPose(int dimension);
/// a * b for two poses of the same type.
Variable composePoses(const Variable& a, const Variable& b);
Variable inversePose(const Variable& a);

/// Noise of a between factor from a translation sigma (m) and a rotation
/// sigma (radians of rotation angle). For Pose3 the factor's rotation error is
/// the quaternion vector part, about half the angle, so its sigma is halved.
Result<NoiseModel> betweenNoise(int dimension, double sigma_translation, double sigma_rotation);
/// Noise of a prior (its rotation error is the rotation vector itself).
Result<NoiseModel> priorNoise(int dimension, double sigma_translation, double sigma_rotation);

/// BetweenPose2Factor or BetweenPose3Factor, by the type of z.
FactorPtr makeBetween(Key i, Key j, const Variable& z, const NoiseModel& noise);

/// The measurement of the factor types the core defines, as a vector in the
/// type's ambient layout; empty for other types.
Eigen::VectorXd measurementOf(const Factor& factor);

}  // namespace omnimapper::core::detail
