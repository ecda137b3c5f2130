// Reading and writing trajectory files as core::Trajectory.
//
// Readers (every file may also be gzip-compressed; zlib reads plain files too):
//  * TUM: `t tx ty tz qx qy qz qw` per line, t in seconds; '#' starts a comment line.
//  * KITTI poses: 12 numbers per line, the 3x4 [R|t] of T_world_cam row-major. Stamps
//    come from an optional times file (one time in seconds per line, as KITTI's
//    times.txt); without one, pose i gets stamp i * kitti_index_period_s (1 s default).
//  * EuRoC ground-truth CSV: `stamp_ns, px, py, pz, qw, qx, qy, qz[, more columns]`,
//    a header line starting with '#'; the stamp is integer nanoseconds (read exactly).
//  * CARMEN logs: the laser poses `x y theta` of FLASER (or ROBOTLASER1: laser_pose_x
//    laser_pose_y laser_pose_theta) messages with the logger timestamp (the last field).
//    All other message types are skipped and counted. If a log has both FLASER and
//    ROBOTLASER1, FLASER is used (they describe the same front laser).
//  * g2o: VERTEX_SE2 `id x y theta` and VERTEX_SE3:QUAT `id x y z qx qy qz qw` (also TORO
//    VERTEX2); the vertex id is the stamp in seconds. Edges and other records are skipped.
//  * KAIST Urban (and MulRan) global_pose.csv: `stamp_ns, r11, r12, r13, tx, r21, r22, r23,
//    ty, r31, r32, r33, tz`, headerless; the 3x4 [R|t] of T_world_vehicle row-major after an
//    integer nanosecond stamp. UTM-sized translations are kept in double (no offset taken).
// With format kAuto the format is detected from the first record (see detectFormat()).
//
// Times in seconds are parsed exactly from their decimal text into nanoseconds (no
// double rounding), so a file this module wrote reads back to the same stamps.
//
// Errors name "<file>:<line>: <what was expected>", e.g.
// "gt.txt:12: TUM expects 8 numbers (t tx ty tz qx qy qz qw), found 7".
// Non-finite numbers, zero or non-unit quaternions (|norm - 1| > 0.01) and KITTI
// rotation blocks that are not rotations are errors; unit quaternions are renormalised.
//
// Timestamp order: the stamps must be strictly increasing. OrderPolicy decides what happens
// when they are not: kFail (default) reports the first offending line; kSkip drops every
// pose whose stamp is not after the last kept one; kReorder sorts by stamp (stable) and then
// drops later duplicates of a stamp. Dropped poses are counted in TrajectoryReadStats.
//
// CARMEN equal stamps: some logs (e.g. MIT CSAIL's) print their stamps with 6 significant
// digits, so runs of consecutive messages share one stamp and only the file order is
// reliable. With CarmenStampPolicy::kSpread (default) the k-th of n laser messages that
// share the stamp s is moved to s + k * gap / n, where gap is the time to the next distinct
// (larger) stamp; a run with no later larger stamp (the last run) uses the per-message
// step of the run before it, or carmen_fallback_period_s if there is none. Only the laser
// messages that make up the trajectory take part (ODOM and others do not), so the spread is
// a property of the laser stream alone. This is applied before the order policy.
#pragma once

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "omnimapper/core/base/status.h"
#include "omnimapper/core/base/timestamp.h"
#include "omnimapper/core/data/trajectory.h"
#include "omnimapper/io/order_policy.h"

namespace omnimapper::io {

enum class TrajectoryFormat { kAuto, kTum, kKitti, kEuroc, kCarmen, kG2o, kKaist };

/// "auto", "tum", "kitti", "euroc", "carmen", "g2o", "kaist".
const char* trajectoryFormatName(TrajectoryFormat format);
/// Inverse of trajectoryFormatName(); the error lists the known names.
core::Result<TrajectoryFormat> parseTrajectoryFormat(const std::string& name);

enum class CarmenStampPolicy {
  kSpread,  ///< spread runs of equal stamps over the following gap (default)
  kKeep,    ///< keep them; the OrderPolicy then treats them as duplicates
};

struct TrajectoryReadOptions {
  TrajectoryFormat format = TrajectoryFormat::kAuto;
  OrderPolicy order_policy = OrderPolicy::kFail;
  /// KITTI: optional times file (one stamp in seconds per line, same count as poses).
  std::filesystem::path kitti_times;
  /// KITTI without a times file: stamp of pose i is i * this (seconds, > 0).
  double kitti_index_period_s = 1.0;
  CarmenStampPolicy carmen_stamps = CarmenStampPolicy::kSpread;
  /// CARMEN kSpread: step for a run of equal stamps when no gap is known (seconds, > 0).
  double carmen_fallback_period_s = 0.1;

  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// What the reader did besides producing poses.
struct TrajectoryReadStats {
  TrajectoryFormat format = TrajectoryFormat::kAuto;  ///< the format actually read
  std::size_t poses_read = 0;                         ///< pose records parsed
  std::size_t skipped_records = 0;     ///< records of other kinds (CARMEN ODOM, g2o edges, ...)
  std::size_t dropped_unsorted = 0;    ///< dropped by kSkip for being before the last stamp
  std::size_t dropped_duplicates = 0;  ///< dropped by kSkip/kReorder for a repeated stamp
  std::size_t reordered = 0;           ///< poses that kReorder moved
  std::size_t spread_stamps = 0;       ///< CARMEN stamps changed by kSpread
};

core::Result<core::Trajectory> readTrajectory(
    const std::filesystem::path& path,
    const TrajectoryReadOptions& options = TrajectoryReadOptions(),
    TrajectoryReadStats* stats = nullptr);

/// Parses `text` as if read from a file named `name` (for errors). A KITTI times file
/// named in options is still read from disk.
core::Result<core::Trajectory> parseTrajectory(
    const std::string& text, const std::string& name,
    const TrajectoryReadOptions& options = TrajectoryReadOptions(),
    TrajectoryReadStats* stats = nullptr);

/// The format of `text` from its first record: a CARMEN message tag (FLASER, ODOM, PARAM,
/// ...) gives kCarmen; a g2o/TORO tag (VERTEX_*, EDGE_*, VERTEX2, ...) gives kG2o; a line
/// of 13 comma-separated numbers with an integer first field and a rotation in the
/// [R|t] positions, without a '#' header, gives kKaist; any other line
/// of comma-separated numbers, or a '#' header with commas followed by one, gives kEuroc;
/// 8 whitespace-separated numbers give kTum; 12 give kKitti. The error says what the first
/// record looked like.
core::Result<TrajectoryFormat> detectTrajectoryFormat(const std::string& text,
                                                      const std::string& name);

/// Parses a decimal number of seconds ("1305031102.175304", "1.13486e+09", "-0.5")
/// exactly into nanoseconds (rounded half away from zero below 1 ns). Fails on anything
/// else, including NaN, Inf and values outside the int64 nanosecond range.
core::Result<core::Timestamp> parseSecondsExact(const std::string& text);

/// Largest |norm - 1| of a quaternion read from any file (trajectories and pose graphs
/// alike, so `eval` and `optimize` accept the same rotations); within it the quaternion is
/// renormalised. A larger error usually means a wrong column order.
constexpr double kQuaternionNormTolerance = 1e-2;
/// (w, x, y, z) normalised, or "<at>quaternion norm is N, expected a unit quaternion (within
/// 0.01; check the column order)". NaN components fail too.
core::Result<Eigen::Quaterniond> unitQuaternion(double w, double x, double y, double z,
                                                const std::string& at);

/// The CARMEN kSpread rule on a sequence of stamps in file order (see the header comment);
/// returns how many stamps changed. fallback_step_ns > 0.
std::size_t spreadEqualStamps(std::vector<core::Timestamp>* stamps, std::int64_t fallback_step_ns);

/// TUM text: a '# timestamp tx ty tz qx qy qz qw' header, then one line per pose with the
/// stamp exact to the nanosecond and 17 significant digits for the rest.
std::string formatTum(const core::Trajectory& trajectory);
/// KITTI text: 12 numbers per pose (17 significant digits). Stamps are not part of the
/// format; formatKittiTimes() gives the matching times file.
std::string formatKitti(const core::Trajectory& trajectory);
std::string formatKittiTimes(const core::Trajectory& trajectory);

/// Written atomically (temporary file + rename).
core::Status writeTum(const std::filesystem::path& path, const core::Trajectory& trajectory);
/// Writes the poses, and the times file too when `times_path` is not empty.
core::Status writeKitti(const std::filesystem::path& path, const core::Trajectory& trajectory,
                        const std::filesystem::path& times_path = {});

}  // namespace omnimapper::io
