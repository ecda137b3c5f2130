// The relation-based error of Kümmerle et al., "On measuring the accuracy of
// SLAM algorithms", Autonomous Robots 27(4), 2009.
//
// A `.relations` file holds one reference relation per line:
//   t1 t2 x y z roll pitch yaw
// t1 and t2 are the stamps (seconds) of two poses of the trajectory, and
// (x y z roll pitch yaw) the reference relative motion delta*_12 = x_1^-1 x_2 in
// the frame of the first pose, with R = Rz(yaw) Ry(pitch) Rx(roll). This is the
// layout of the relation files published with the paper as cartographer's
// relations_text_file.h documents it; blank lines and '#' comments are ignored.
// For 2D logs z, roll and pitch are 0.
//
// The error of a relation is delta_12 (-) delta*_12 = (delta*_12)^-1 delta_12 with
// delta_12 = x_1^-1 x_2 from the evaluated trajectory; its translation norm
// (metres) and rotation angle (degrees) are summarised as absolute and squared
// errors. The paper reports the mean and standard deviation of the absolute
// translational error; `translation.mean` and `translation.std` are these (std as
// the population deviation, see statistics.h).
//
// The poses of the trajectory at t1 and t2 are the ones with the nearest stamp within
// max_diff_s, or interpolated between neighbours (interpolate = true). offset_s is
// added to the trajectory's stamps first (as eval's --offset for trajectories): the
// pose for a relation stamp t is the trajectory's at t - offset_s. A relation
// whose stamps have no pose is counted in `missing` and left out, unless
// fail_on_missing.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/math/pose3.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/eval/statistics.h"

namespace omnimapper::eval {

struct Relation {
  core::Timestamp t1;
  core::Timestamp t2;
  core::Pose3 T_1_2;     ///< the reference relative motion
  std::size_t line = 0;  ///< 1-based line in the file
};

/// Errors name "<file>:<line>: <what was expected>".
core::Result<std::vector<Relation>> readRelations(const std::filesystem::path& path);
core::Result<std::vector<Relation>> parseRelations(const std::string& text,
                                                   const std::string& name);

struct RelationErrorOptions {
  double max_diff_s = 0.01;  ///< nearest-pose lookup tolerance, seconds, >= 0
  bool interpolate = false;  ///< interpolate poses instead of taking the nearest
  double offset_s = 0.0;     ///< added to the trajectory's stamps, seconds, finite
  bool fail_on_missing = false;
  std::string validate() const;
};

struct RelationErrorResult {
  ErrorStats translation;           ///< metres
  ErrorStats rotation_deg;          ///< degrees
  ErrorStats translation_squared;   ///< m^2
  ErrorStats rotation_deg_squared;  ///< deg^2
  std::size_t used = 0;
  std::size_t missing = 0;
  std::vector<core::Timestamp> stamps;  ///< t2 of each used relation
  std::vector<double> translation_errors;
  std::vector<double> rotation_errors_deg;
};

/// Fails when no relation can be evaluated, or on a missing pose with fail_on_missing.
core::Result<RelationErrorResult> computeRelationError(
    const core::Trajectory& trajectory, const std::vector<Relation>& relations,
    const RelationErrorOptions& options = RelationErrorOptions());

}  // namespace omnimapper::eval
