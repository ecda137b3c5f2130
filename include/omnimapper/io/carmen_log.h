// CARMEN log messages (the Carnegie Mellon Robot Navigation Toolkit's text
// log, .clf / .log, as the Radish and Freiburg laser data sets ship them):
// parsing one line into a message and formatting a message back into a line.
// The dataset reader ("carmen") and `omnimapper perturb-odometry` share it.
//
// Message lines handled (fields separated by blanks; all poses are x y in
// metres and theta in radians, in the odometry frame):
//   ODOM x y theta tv rv accel ipc_timestamp hostname logger_timestamp
//   FLASER n r_1..r_n x y theta odom_x odom_y odom_theta ipc_timestamp hostname logger_timestamp
//   RLASER (same as FLASER, the rear laser)
//   ROBOTLASER1 laser_type start_angle fov angular_resolution max_range accuracy remission_mode
//               n r_1..r_n m e_1..e_m laser_x laser_y laser_theta robot_x robot_y robot_theta
//               tv rv forward_safety_dist side_safety_dist turn_axis ipc_timestamp hostname
//               logger_timestamp
//   RAWLASER1..RAWLASER4 laser_type start_angle fov angular_resolution max_range accuracy
//               remission_mode n r_1..r_n m e_1..e_m ipc_timestamp hostname logger_timestamp
//               (no pose at all: its odometry comes from the ODOM messages)
//   PARAM name value [ipc_timestamp hostname logger_timestamp]
// Every other tag is kOther (kept verbatim, so a rewritten log loses nothing).
//
// FLASER/RLASER carry no beam geometry: the caller supplies it
// (CarmenLaserGeometry). CARMEN's convention for an n-beam scan over a field
// of view F starting at -F/2: beams at both ends (increment F/(n-1)) when n
// is odd (181, 361: 1 and 0.5 degrees for F = 180), F/n when n is even
// (180, 360: the SICK LMS "interlaced" counts).
//
// Stamps: both are parsed. `stamp` is the logger_timestamp (the last field),
// the time io::readTrajectory uses; `ipc_stamp` is the ipc_timestamp, the
// clock the published Radish relations (Kuemmerle et al. 2009) use -- in the
// raw ACES log it is 70.18 s ahead of the logger's. Both are also kept as the
// text the log printed, so formatting a parsed message gives the same stamps
// back exactly.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "omnimapper/core/math/pose2.h"
#include "omnimapper/core/data/sensor_data.h"
#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"

namespace omnimapper::io {

/// Beam geometry for FLASER/RLASER lines (ROBOTLASER1 carries its own).
struct CarmenLaserGeometry {
  double fov_rad = M_PI;          ///< field of view
  double start_angle_rad = -M_PI / 2.0;
  /// Angle between beams; 0: CARMEN's rule from the beam count (file comment).
  double angle_increment_rad = 0.0;
  double max_range_m = 80.0;  ///< readings at or beyond are "no return"
  double min_range_m = 0.0;

  double incrementFor(std::size_t beams) const;
};

struct CarmenMessage {
  enum class Type { kOdom, kFrontLaser, kRearLaser, kRobotLaser, kRawLaser, kParam, kOther };

  Type type = Type::kOther;
  std::string tag;  ///< as written: ODOM, FLASER, RLASER, ROBOTLASER1, PARAM, ...

  // ODOM
  core::Pose2 odom;  ///< ODOM's pose; for lasers, the robot/odometry pose
  double tv = 0.0, rv = 0.0, accel = 0.0;

  // Lasers (FLASER, RLASER, ROBOTLASER1): geometry, ranges, the laser pose and
  // the odometry pose (scan.laser_pose / scan.odometry_pose are set too).
  core::LaserScan scan;
  core::Pose2 laser_pose;
  // ROBOTLASER1 and RAWLASERn: the fields that have no place in LaserScan, verbatim.
  std::vector<std::string> robotlaser_extra;  ///< laser_type, accuracy, remission_mode
  std::vector<std::string> remissions;
  int raw_laser_id = 0;  ///< RAWLASERn: n (1..4); its scan has no laser/odometry pose
  std::vector<std::string> robotlaser_tail;   ///< tv rv forward side turn_axis

  // PARAM
  std::string param_name, param_value;

  // Stamps and host as written (empty for PARAM lines without them).
  std::string ipc_timestamp, hostname, logger_timestamp;
  /// logger_timestamp parsed exactly; nullopt when the line has none.
  std::optional<core::Timestamp> stamp;
  /// ipc_timestamp parsed exactly; nullopt when the line has none.
  std::optional<core::Timestamp> ipc_stamp;

  /// kOther: the line as read.
  std::string raw;

  /// A laser message with laser and odometry poses (FLASER, RLASER, ROBOTLASER1).
  bool isLaser() const {
    return type == Type::kFrontLaser || type == Type::kRearLaser || type == Type::kRobotLaser;
  }
  /// Any message with a scan: isLaser() or RAWLASERn (no poses).
  bool hasScan() const { return isLaser() || type == Type::kRawLaser; }
};

/// True for comment lines ('#') and blank lines.
bool isCarmenComment(std::string_view line);

/// Parses one non-comment line. `where` prefixes errors (e.g. "intel.log:12: ").
/// Errors: a field count that does not match the tag's layout (with the
/// layout spelled out), a non-numeric or non-finite number, a bad stamp.
core::Result<CarmenMessage> parseCarmenLine(std::string_view line,
                                            const CarmenLaserGeometry& geometry,
                                            const std::string& where);

/// The message as one log line (no newline). Numbers are printed with 9
/// significant digits for ranges and poses (CARMEN prints 6), stamps as stored.
std::string formatCarmenLine(const CarmenMessage& message);

}  // namespace omnimapper::io
