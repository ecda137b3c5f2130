#include "omnimapper/io/trajectory_file.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>
#include <system_error>
#include <utility>

#include "carmen_fields.h"
#include "field_views.h"
#include "omnimapper/core/base/enum_names.h"
#include "omnimapper/io/atomic_file.h"
#include "omnimapper/io/line_source.h"

// Reader policies beyond trajectory_file.h, stated once here:
//  * Blank lines and lines whose first non-blank character is '#' are ignored everywhere;
//    '\r' before '\n' is tolerated. Fields are separated by blanks (tabs count), EuRoC's by
//    commas with optional blanks around them.
//  * TUM and KITTI lines must have exactly 8 and 12 numbers; EuRoC lines at least 8 (the
//    velocity and bias columns are ignored). CARMEN FLASER/ROBOTLASER1 lines must have the
//    field count their reading counts imply. A g2o vertex must have exactly its numbers.
//  * A quaternion whose norm is off 1 by more than kQuaternionNormTolerance is an error
//    (it usually means a wrong column order); within it, it is renormalised. A KITTI
//    rotation block must satisfy |R^T R - I| < kRotationTolerance element-wise and det > 0.
//  * The KITTI index period and the CARMEN rules are in trajectory_file.h.

namespace omnimapper::io {

namespace {

using core::Pose3;
using core::Result;
using core::Status;
using core::Timestamp;
using core::Trajectory;

constexpr double kRotationTolerance = 1e-2;

// ---- small text helpers --------------------------------------------------------------

bool isBlank(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f'; }

std::string_view trim(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) {
    s.remove_prefix(1);
  }
  while (!s.empty() && isBlank(s.back())) {
    s.remove_suffix(1);
  }
  return s;
}

// Blank or a '#' comment.
bool isIgnorable(std::string_view line) {
  const std::string_view t = trim(line);
  return t.empty() || t.front() == '#';
}

std::vector<std::string_view> splitCommas(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t c = s.find(',', start);
    out.push_back(trim(s.substr(start, c == std::string_view::npos ? s.npos : c - start)));
    if (c == std::string_view::npos) {
      break;
    }
    start = c + 1;
  }
  // A trailing comma leaves one empty field; tolerate it.
  if (out.size() > 1 && out.back().empty()) {
    out.pop_back();
  }
  return out;
}

std::string where(const std::string& name, std::size_t line) {
  return name + ":" + std::to_string(line) + ": ";
}

// A finite double that spans the whole token.
bool parseDouble(std::string_view token, double* out) {
  if (token.empty() || token.size() > 64) {
    return false;
  }
  char buf[80];
  std::memcpy(buf, token.data(), token.size());
  buf[token.size()] = '\0';
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(buf, &end);
  if (end != buf + token.size() || !std::isfinite(v)) {
    return false;
  }
  *out = v;
  return true;
}

bool parseInt64(std::string_view token, std::int64_t* out) {
  if (!token.empty() && token.front() == '+') {
    token.remove_prefix(1);
  }
  if (token.empty()) {
    return false;
  }
  const auto r = std::from_chars(token.data(), token.data() + token.size(), *out);
  return r.ec == std::errc() && r.ptr == token.data() + token.size();
}

// The integer-nanosecond stamp of a CSV pose line (EuRoC, KAIST).
Result<Timestamp> parseNanosecondStamp(std::string_view token, const std::string& at) {
  std::int64_t ns = 0;
  if (!parseInt64(token, &ns)) {
    return Status::Error(at + "stamp is '" + std::string(token) +
                         "', expected integer nanoseconds");
  }
  return Timestamp(ns);
}

// Parses `fields[first .. first+count)` as finite doubles; the error names the field.
Status parseNumbers(const std::vector<std::string_view>& fields, std::size_t first,
                    std::size_t count, double* out, const std::string& at,
                    const char* const* names) {
  for (std::size_t k = 0; k < count; ++k) {
    if (!parseDouble(fields[first + k], &out[k])) {
      std::string field =
          names != nullptr ? std::string(names[k]) : "field " + std::to_string(first + k + 1);
      return Status::Error(at + field + " is '" + std::string(fields[first + k]) +
                           "', expected a finite number");
    }
  }
  return Status::Ok();
}

Pose3 planarPose(double x, double y, double theta) {
  return Pose3(Eigen::Quaterniond(Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ())),
               Eigen::Vector3d(x, y, 0.0));
}

// ---- records and the order policy ----------------------------------------------------

struct Record {
  Timestamp stamp;
  Pose3 pose;
  std::size_t line;
};

Result<Trajectory> buildTrajectory(std::vector<Record> records, OrderPolicy policy,
                                   const std::string& name, TrajectoryReadStats* stats) {
  stats->poses_read = records.size();
  const auto at = [&](const Record& r) { return where(name, r.line); };
  const auto fail = [&](const Record& b, const Record& a, bool duplicate) {
    return where(name, b.line) + "timestamp " + b.stamp.toString() + " s is " +
           (duplicate ? "a duplicate of" : "before") + " the one on line " +
           std::to_string(a.line) + " (" + a.stamp.toString() +
           " s); timestamps must be strictly increasing (order policy 'fail'; 'skip' or "
           "'reorder' accept such files)";
  };
  OrderCounts counts;
  if (Status s = applyOrderPolicyWith(records, policy, at, fail, &counts); !s.ok()) return s;
  stats->dropped_unsorted = counts.dropped_unsorted;
  stats->dropped_duplicates = counts.dropped_duplicates;
  stats->reordered = counts.reordered;
  std::vector<core::StampedPose3> poses;
  poses.reserve(records.size());
  for (const Record& r : records) poses.push_back({r.stamp, r.pose});
  return Trajectory::fromPoses(std::move(poses));
}

// ---- per-format record parsers ---------------------------------------------------------
//
// Every format is one row of kRecordParsers: how its fields are separated, a parser for
// one record line (comments and blank lines are dropped before) and an optional step
// over all records once the file is read. readRecords() runs a row over a LineSource.

using Fields = std::vector<std::string_view>;

struct ParseContext {
  const std::string& name;
  const TrajectoryReadOptions& options;
  TrajectoryReadStats* stats;
  std::vector<Record> records;
  std::vector<Record> robotlaser;  // CARMEN: ROBOTLASER1 poses, used when there is no FLASER
  std::size_t other = 0;           // CARMEN: messages of other types
};

// The 3x4 [R|t] stored row-major in v[0..12) as a pose. R must be a rotation within
// kRotationTolerance.
Result<Pose3> poseFrom3x4(const double* v, const std::string& at) {
  Eigen::Matrix3d r;
  r << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (!(off < kRotationTolerance) || !(r.determinant() > 0.0)) {
    char buf[96];
    std::snprintf(buf, sizeof(buf), "max |R^T R - I| = %.3g, det = %.6g", off, r.determinant());
    return Status::Error(at + "the 3x3 block is not a rotation (" + buf +
                         "), expected [R|t] row-major");
  }
  // Files store R to ~7 digits, so it is only nearly orthonormal. The nearest rotation
  // in the Frobenius norm (U V^T of the SVD, the polar factor) changes it least; the
  // quaternion-from-matrix route alone would move it ~10x more (seen on KITTI 00).
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Matrix3d nearest = svd.matrixU() * svd.matrixV().transpose();
  return Pose3(nearest, Eigen::Vector3d(v[3], v[7], v[11]));
}

// Translation then a quaternion (w, x, y, z given by position in v) as a pose.
Result<Pose3> poseFromQuaternion(const double* v, int w, int x, int y, int z, int t,
                                 const std::string& at) {
  auto q = unitQuaternion(v[w], v[x], v[y], v[z], at);
  if (!q.ok()) return q.status();
  return Pose3(*q, Eigen::Vector3d(v[t], v[t + 1], v[t + 2]));
}

Status tumRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  static const char* const kNames[] = {"t", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
  if (f.size() != 8) {
    return Status::Error(at + "TUM expects 8 numbers (t tx ty tz qx qy qz qw), found " +
                         std::to_string(f.size()) + " fields");
  }
  auto t = parseSecondsExact(std::string(f[0]));
  if (!t.ok()) {
    return Status::Error(at + "t is '" + std::string(f[0]) + "', expected a time in seconds");
  }
  double v[7];
  if (Status s = parseNumbers(f, 1, 7, v, at, kNames + 1); !s.ok()) return s;
  auto pose = poseFromQuaternion(v, 6, 3, 4, 5, 0, at);
  if (!pose.ok()) return pose.status();
  ctx.records.push_back({*t, *pose, line});
  return Status::Ok();
}

Status kittiRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  if (f.size() != 12) {
    return Status::Error(at + "KITTI expects 12 numbers (the 3x4 [R|t] row-major), found " +
                         std::to_string(f.size()) + " fields");
  }
  double v[12];
  if (Status s = parseNumbers(f, 0, 12, v, at, nullptr); !s.ok()) return s;
  auto pose = poseFrom3x4(v, at);
  if (!pose.ok()) return pose.status();
  ctx.records.push_back({Timestamp(), *pose, line});
  return Status::Ok();
}

Result<std::vector<Timestamp>> readKittiTimes(const std::filesystem::path& path) {
  auto lines = LineSource::open(path);
  if (!lines.ok()) return lines.status();
  const std::string name = path.string();
  std::vector<Timestamp> out;
  const Status read = lines->forEach("", [&](const std::string& text) {
    if (isIgnorable(text)) return Status::Ok();
    const std::string at = where(name, lines->lineNumber());
    const auto f = detail::blankFieldViews(text);
    if (f.size() != 1) {
      return Status::Error(at + "a KITTI times file expects one time in seconds per line, found " +
                           std::to_string(f.size()) + " fields");
    }
    auto t = parseSecondsExact(std::string(f[0]));
    if (!t.ok()) {
      return Status::Error(at + "'" + std::string(f[0]) + "' is not a time in seconds");
    }
    out.push_back(*t);
    return Status::Ok();
  });
  if (!read.ok()) return read;
  return out;
}

// KITTI poses have no stamps: the times file's, or index * period.
Status kittiStamps(ParseContext& ctx) {
  std::vector<Record>& out = ctx.records;
  const TrajectoryReadOptions& options = ctx.options;
  if (options.kitti_times.empty()) {
    const double period_ns = options.kitti_index_period_s * 1e9;
    for (std::size_t i = 0; i < out.size(); ++i) {
      out[i].stamp =
          Timestamp(static_cast<std::int64_t>(std::llround(static_cast<double>(i) * period_ns)));
    }
    return Status::Ok();
  }
  auto times = readKittiTimes(options.kitti_times);
  if (!times.ok()) return times.status();
  if (times->size() != out.size()) {
    return Status::Error(options.kitti_times.string() + ": has " + std::to_string(times->size()) +
                         " times but '" + ctx.name + "' has " + std::to_string(out.size()) +
                         " poses; expected one time per pose");
  }
  for (std::size_t i = 0; i < out.size(); ++i) out[i].stamp = (*times)[i];
  return Status::Ok();
}

Status eurocRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  static const char* const kNames[] = {"p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
  if (f.size() < 8) {
    return Status::Error(at +
                         "EuRoC expects at least 8 comma-separated values "
                         "(stamp_ns, px, py, pz, qw, qx, qy, qz), found " +
                         std::to_string(f.size()));
  }
  auto stamp = parseNanosecondStamp(f[0], at);
  if (!stamp.ok()) return stamp.status();
  double v[7];
  if (Status s = parseNumbers(f, 1, 7, v, at, kNames); !s.ok()) return s;
  auto pose = poseFromQuaternion(v, 3, 4, 5, 6, 0, at);
  if (!pose.ok()) return pose.status();
  ctx.records.push_back({*stamp, *pose, line});
  return Status::Ok();
}

// KAIST Urban / MulRan global_pose.csv: `stamp_ns, r11, r12, r13, tx, r21, r22, r23, ty,
// r31, r32, r33, tz` (the 3x4 [R|t] row-major after an integer nanosecond stamp). The
// translations are UTM metres (~3e5, ~4e6): parsed and kept in double, which resolves
// them to ~1e-9 m.
Status kaistRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  if (f.size() != 13) {
    return Status::Error(at +
                         "KAIST global_pose expects 13 comma-separated values (stamp_ns, "
                         "r11, r12, r13, tx, r21, r22, r23, ty, r31, r32, r33, tz), found " +
                         std::to_string(f.size()));
  }
  auto stamp = parseNanosecondStamp(f[0], at);
  if (!stamp.ok()) return stamp.status();
  double v[12];
  if (Status s = parseNumbers(f, 1, 12, v, at, nullptr); !s.ok()) return s;
  auto pose = poseFrom3x4(v, at);
  if (!pose.ok()) return pose.status();
  ctx.records.push_back({*stamp, *pose, line});
  return Status::Ok();
}

// True when `fields` look like a KAIST global_pose row: 13 values, an integer stamp and
// a 3x3 block that is a rotation.
bool looksLikeKaist(const Fields& fields) {
  if (fields.size() != 13) {
    return false;
  }
  std::int64_t ns = 0;
  double v[12];
  if (!parseInt64(fields[0], &ns)) {
    return false;
  }
  for (std::size_t k = 0; k < 12; ++k) {
    if (!parseDouble(fields[k + 1], &v[k])) {
      return false;
    }
  }
  return poseFrom3x4(v, "").ok();
}

bool isCarmenTag(std::string_view tag) {
  static constexpr std::string_view kTags[] = {
      "FLASER",      "RLASER",        "LASER3",           "LASER4",
      "ROBOTLASER0", "ROBOTLASER1",   "ROBOTLASER2",      "RAWLASER1",
      "RAWLASER2",   "RAWLASER3",     "RAWLASER4",        "ODOM",
      "PARAM",       "SYNC",          "TRUEPOS",          "NEFF",
      "GPSNMEA",     "NMEAGGA",       "NMEARMC",          "SONAR",
      "BUMPER",      "SCANMARK",      "POSITIONLASER",    "IMU",
      "VECTORMOVE",  "ROBOTVELOCITY", "FOLLOWTRAJECTORY", "BASEVELOCITY"};
  return std::find(std::begin(kTags), std::end(kTags), tag) != std::end(kTags);
}

bool isG2oTag(std::string_view tag) {
  auto starts = [&](std::string_view p) { return tag.substr(0, p.size()) == p; };
  return starts("VERTEX") || starts("EDGE") || tag == "FIX" || starts("PARAMS_");
}

// Where the x y theta pose starts in a FLASER or ROBOTLASER1 line, checking the field
// count its reading (and remission) counts imply.
Result<std::size_t> carmenLaserPoseField(const Fields& f, const std::string& at) {
  std::size_t n = 0;
  if (f.front() == "FLASER") {
    if (Status s = detail::carmenFrontLaserCount(f, at, &n); !s) return s;
    return 2 + n;
  }
  // ROBOTLASER1 type start fov res max_range accuracy remission_mode n r_1..r_n
  // m e_1..e_m laser_x laser_y laser_theta robot_x robot_y robot_theta tv rv
  // forward_safety side_safety turn_axis ipc_timestamp host logger_ts
  std::size_t m = 0;
  if (Status s = detail::carmenOwnGeometryCounts(f, 11 + 3, at, "", "", &n, &m); !s) return s;
  return 10 + n + m;
}

Status carmenRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  const std::string_view tag = f.front();
  if (tag != "FLASER" && tag != "ROBOTLASER1") {
    if (!isCarmenTag(tag) && !std::isupper(static_cast<unsigned char>(tag.front()))) {
      return Status::Error(at + "'" + std::string(tag) +
                           "' is not a CARMEN message tag (expected FLASER, ROBOTLASER1, "
                           "ODOM, PARAM, ...)");
    }
    ++ctx.other;
    return Status::Ok();
  }
  auto pose_at = carmenLaserPoseField(f, at);
  if (!pose_at.ok()) return pose_at.status();
  static const char* const kNames[] = {"x", "y", "theta"};
  double v[3];
  if (Status s = parseNumbers(f, *pose_at, 3, v, at, kNames); !s.ok()) return s;
  auto t = parseSecondsExact(std::string(f.back()));
  if (!t.ok()) {
    return Status::Error(at + "logger_timestamp is '" + std::string(f.back()) +
                         "', expected a time in seconds");
  }
  (tag == "FLASER" ? ctx.records : ctx.robotlaser)
      .push_back({*t, planarPose(v[0], v[1], v[2]), line});
  return Status::Ok();
}

// FLASER poses when there are any, else ROBOTLASER1's; then the equal-stamp policy.
Status carmenSelectAndSpread(ParseContext& ctx) {
  // The laser messages of the type not used count as skipped records too.
  const bool use_flaser = !ctx.records.empty();
  ctx.stats->skipped_records = ctx.other + (use_flaser ? ctx.robotlaser.size() : 0);
  if (!use_flaser) ctx.records = std::move(ctx.robotlaser);
  if (ctx.options.carmen_stamps != CarmenStampPolicy::kSpread) return Status::Ok();
  std::vector<Timestamp> stamps;
  stamps.reserve(ctx.records.size());
  for (const Record& r : ctx.records) stamps.push_back(r.stamp);
  ctx.stats->spread_stamps = spreadEqualStamps(
      &stamps, static_cast<std::int64_t>(std::llround(ctx.options.carmen_fallback_period_s * 1e9)));
  for (std::size_t i = 0; i < ctx.records.size(); ++i) ctx.records[i].stamp = stamps[i];
  return Status::Ok();
}

Status g2oRecord(const Fields& f, const std::string& at, std::size_t line, ParseContext& ctx) {
  const std::string_view tag = f.front();
  std::size_t numbers = 0;
  if (tag == "VERTEX_SE2" || tag == "VERTEX2") {
    numbers = 4;
  } else if (tag == "VERTEX_SE3:QUAT") {
    numbers = 8;
  } else if (isG2oTag(tag) || tag == "ROBOTLASER1") {
    ++ctx.stats->skipped_records;
    return Status::Ok();
  } else {
    return Status::Error(at + "'" + std::string(tag) +
                         "' is not a g2o record tag (expected VERTEX_SE2, VERTEX_SE3:QUAT, "
                         "EDGE_..., FIX)");
  }
  if (f.size() != numbers + 1) {
    return Status::Error(
        at + std::string(tag) + " expects " + std::to_string(numbers) +
        (numbers == 4 ? " numbers (id x y theta)" : " numbers (id x y z qx qy qz qw)") +
        ", found " + std::to_string(f.size() - 1));
  }
  std::int64_t id = 0;
  // One vertex per second of "time": ids up to ~9.2e9 fit int64 nanoseconds.
  if (!parseInt64(f[1], &id) || id < 0 || id > 9000000000LL) {
    return Status::Error(at + "vertex id is '" + std::string(f[1]) +
                         "', expected a non-negative integer");
  }
  const Timestamp stamp(id * 1000000000LL);
  double v[7];
  if (numbers == 4) {
    static const char* const kNames[] = {"x", "y", "theta"};
    if (Status s = parseNumbers(f, 2, 3, v, at, kNames); !s.ok()) return s;
    ctx.records.push_back({stamp, planarPose(v[0], v[1], v[2]), line});
    return Status::Ok();
  }
  static const char* const kNames[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  if (Status s = parseNumbers(f, 2, 7, v, at, kNames); !s.ok()) return s;
  auto pose = poseFromQuaternion(v, 6, 3, 4, 5, 0, at);
  if (!pose.ok()) return pose.status();
  ctx.records.push_back({stamp, *pose, line});
  return Status::Ok();
}

Status g2oHasVertices(ParseContext& ctx) {
  if (!ctx.records.empty()) return Status::Ok();
  return Status::Error(ctx.name +
                       ": no VERTEX_SE2 or VERTEX_SE3:QUAT records (a g2o file with "
                       "edges only has no trajectory)");
}

struct RecordParser {
  TrajectoryFormat format;
  bool commas;  ///< fields separated by commas (else by blanks)
  Status (*record)(const Fields& fields, const std::string& at, std::size_t line,
                   ParseContext& ctx);
  Status (*finish)(ParseContext& ctx);  ///< after the last line; may be null
};

constexpr RecordParser kRecordParsers[] = {
    {TrajectoryFormat::kTum, false, tumRecord, nullptr},
    {TrajectoryFormat::kKitti, false, kittiRecord, kittiStamps},
    {TrajectoryFormat::kEuroc, true, eurocRecord, nullptr},
    {TrajectoryFormat::kCarmen, false, carmenRecord, carmenSelectAndSpread},
    {TrajectoryFormat::kG2o, false, g2oRecord, g2oHasVertices},
    {TrajectoryFormat::kKaist, true, kaistRecord, nullptr},
};

// Every record of `lines` in `format` (not kAuto), in file order.
Result<std::vector<Record>> readRecords(LineSource& lines, TrajectoryFormat format,
                                        const std::string& name,
                                        const TrajectoryReadOptions& options,
                                        TrajectoryReadStats* stats) {
  const RecordParser* parser = nullptr;
  for (const RecordParser& p : kRecordParsers) {
    if (p.format == format) parser = &p;
  }
  if (parser == nullptr) return Status::Error(name + ": no parser for format 'auto'");
  ParseContext ctx{name, options, stats, {}, {}, 0};
  const Status read = lines.forEach("", [&](const std::string& text) {
    if (isIgnorable(text)) return Status::Ok();
    const Fields fields = parser->commas ? splitCommas(text) : detail::blankFieldViews(text);
    const std::size_t line = lines.lineNumber();
    return parser->record(fields, where(name, line), line, ctx);
  });
  if (!read.ok()) return read;
  if (parser->finish != nullptr) {
    if (Status s = parser->finish(ctx); !s.ok()) return s;
  }
  return std::move(ctx.records);
}

// The format of the first record of `lines` (see detectTrajectoryFormat).
Result<TrajectoryFormat> detectFormat(LineSource& lines, const std::string& name) {
  bool csv_header = false;
  std::string text;
  while (true) {
    auto more = lines.next(&text);
    if (!more.ok()) return more.status();
    if (!*more) break;
    const std::string_view t = trim(text);
    if (t.empty()) {
      continue;
    }
    if (t.front() == '#') {
      if (t.find(',') != std::string_view::npos) {
        csv_header = true;
      }
      continue;
    }
    const std::string at = where(name, lines.lineNumber());
    const auto f = detail::blankFieldViews(t);
    const std::string_view tag = f.front();
    if (std::isalpha(static_cast<unsigned char>(tag.front()))) {
      if (isG2oTag(tag)) {
        return TrajectoryFormat::kG2o;
      }
      if (isCarmenTag(tag)) {
        return TrajectoryFormat::kCarmen;
      }
      return Status::Error(at + "cannot detect the trajectory format: '" + std::string(tag) +
                           "' is neither a CARMEN message nor a g2o record tag");
    }
    if (!csv_header && looksLikeKaist(splitCommas(t))) {
      return TrajectoryFormat::kKaist;
    }
    if (t.find(',') != std::string_view::npos || csv_header) {
      return TrajectoryFormat::kEuroc;
    }
    if (f.size() == 8) {
      return TrajectoryFormat::kTum;
    }
    if (f.size() == 12) {
      return TrajectoryFormat::kKitti;
    }
    return Status::Error(at + "cannot detect the trajectory format: the first record has " +
                         std::to_string(f.size()) +
                         " fields; expected 8 (TUM), 12 (KITTI), comma-separated values "
                         "(EuRoC), a CARMEN message or a g2o vertex");
  }
  return Status::Error(name + ": no records (the file is empty or only comments)");
}

// Detects the format when asked, then parses. `open()` gives a LineSource over the text
// from its start (called once, or twice when detecting).
template <typename Open>
Result<Trajectory> parseFrom(const Open& open, const std::string& name,
                             const TrajectoryReadOptions& options, TrajectoryReadStats* stats) {
  if (const std::string err = options.validate(); !err.empty()) {
    return Status::Error("TrajectoryReadOptions: " + err);
  }
  TrajectoryReadStats local;
  TrajectoryReadStats* st = stats != nullptr ? stats : &local;
  *st = TrajectoryReadStats();
  TrajectoryFormat format = options.format;
  if (format == TrajectoryFormat::kAuto) {
    auto lines = open();
    if (!lines.ok()) return lines.status();
    auto detected = detectFormat(*lines, name);
    if (!detected.ok()) return detected.status();
    format = *detected;
  }
  st->format = format;
  auto lines = open();
  if (!lines.ok()) return lines.status();
  auto records = readRecords(*lines, format, name, options, st);
  if (!records.ok()) return records.status();
  if (records->empty()) {
    return Status::Error(name + ": no " + trajectoryFormatName(format) + " pose records");
  }
  return buildTrajectory(std::move(records).value(), options.order_policy, name, st);
}

std::string formatNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

// ---- public helpers -------------------------------------------------------------------

namespace {
constexpr core::EnumName<TrajectoryFormat> kTrajectoryFormatNames[] = {
    {TrajectoryFormat::kAuto, "auto"},     {TrajectoryFormat::kTum, "tum"},
    {TrajectoryFormat::kKitti, "kitti"},   {TrajectoryFormat::kEuroc, "euroc"},
    {TrajectoryFormat::kCarmen, "carmen"}, {TrajectoryFormat::kG2o, "g2o"},
    {TrajectoryFormat::kKaist, "kaist"}};
}  // namespace

const char* trajectoryFormatName(TrajectoryFormat format) {
  return core::enumName(kTrajectoryFormatNames, format);
}

Result<TrajectoryFormat> parseTrajectoryFormat(const std::string& name) {
  return core::parseEnum(kTrajectoryFormatNames, name, "trajectory format");
}

std::string TrajectoryReadOptions::validate() const {
  if (!(kitti_index_period_s > 0.0) || !std::isfinite(kitti_index_period_s)) {
    return "kitti_index_period_s must be a positive number of seconds";
  }
  if (!(carmen_fallback_period_s > 0.0) || !std::isfinite(carmen_fallback_period_s)) {
    return "carmen_fallback_period_s must be a positive number of seconds";
  }
  return {};
}

namespace {

// A decimal number as (-1)^negative * mantissa * 10^exp10, with up to 19 significant
// digits in the mantissa (< 1e19 < 1.8e19 fits 64 bits); the first dropped digit is kept
// for rounding.
struct Decimal {
  bool negative = false;
  std::uint64_t mantissa = 0;
  int exp10 = 0;
  int first_dropped = -1;
};

// Appends the digits of text[i..] (stopping at a non-digit) to `d`; true when there was
// at least one.
bool scanDigits(const std::string& text, std::size_t& i, bool fraction, Decimal& d, int& digits) {
  bool any = false;
  while (i < text.size() && text[i] >= '0' && text[i] <= '9') {
    const int digit = text[i++] - '0';
    any = true;
    if (d.mantissa == 0 && digit == 0) {
      if (fraction) --d.exp10;  // leading zeros carry no digit, only the scale
    } else if (digits < 19) {
      d.mantissa = d.mantissa * 10 + static_cast<std::uint64_t>(digit);
      ++digits;
      if (fraction) --d.exp10;
    } else {
      if (d.first_dropped < 0) d.first_dropped = digit;
      if (!fraction) ++d.exp10;
    }
  }
  return any;
}

// [+-]digits[.digits][(e|E)[+-]digits], nothing else; nullopt when `text` is not that.
std::optional<Decimal> scanDecimal(const std::string& text) {
  Decimal d;
  std::size_t i = 0;
  const std::size_t n = text.size();
  if (i < n && (text[i] == '+' || text[i] == '-')) d.negative = text[i++] == '-';
  int digits = 0;
  bool any = scanDigits(text, i, false, d, digits);
  if (i < n && text[i] == '.') {
    ++i;
    any = scanDigits(text, i, true, d, digits) || any;
  }
  if (!any) return std::nullopt;
  if (i < n && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    bool eneg = false;
    if (i < n && (text[i] == '+' || text[i] == '-')) eneg = text[i++] == '-';
    if (i >= n || text[i] < '0' || text[i] > '9') return std::nullopt;
    int e = 0;
    while (i < n && text[i] >= '0' && text[i] <= '9') {
      if (e < 100000) e = e * 10 + (text[i] - '0');
      ++i;
    }
    d.exp10 += eneg ? -e : e;
  }
  if (i != n) return std::nullopt;
  return d;
}

// mantissa * 10^(exp10 + 9) nanoseconds, rounded half away from zero; error outside int64.
Result<Timestamp> toNanoseconds(Decimal d, const std::string& text) {
  if (d.first_dropped >= 5) ++d.mantissa;  // round the 20th digit (ties away; fine at 1e-19)
  if (d.mantissa == 0) return Timestamp(0);
  const int p = d.exp10 + 9;
  constexpr std::uint64_t kMax =
      static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max());
  const auto out_of_range = [&] {
    return Status::Error("'" + text + "' seconds is outside the int64 nanosecond range");
  };
  std::uint64_t ns = d.mantissa;
  if (p >= 0) {
    for (int k = 0; k < p; ++k) {
      if (ns > kMax / 10) return out_of_range();
      ns *= 10;
    }
  } else if (-p > 19) {
    ns = 0;  // mantissa < 1e19 <= 10^k / 10: below half a nanosecond
  } else {
    std::uint64_t pow = 1;
    for (int j = 0; j < -p; ++j) pow *= 10;
    const std::uint64_t q = d.mantissa / pow, r = d.mantissa % pow;
    ns = q + (r >= pow - r ? 1 : 0);  // half away from zero
  }
  if (ns > kMax) return out_of_range();
  const auto v = static_cast<std::int64_t>(ns);
  return Timestamp(d.negative ? -v : v);
}

}  // namespace

Result<Timestamp> parseSecondsExact(const std::string& text) {
  const std::optional<Decimal> d = scanDecimal(text);
  if (!d) return Status::Error("'" + text + "' is not a decimal number of seconds");
  return toNanoseconds(*d, text);
}

Result<Eigen::Quaterniond> unitQuaternion(double w, double x, double y, double z,
                                          const std::string& at) {
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(std::abs(n - 1.0) <= kQuaternionNormTolerance)) {
    char buf[128];
    std::snprintf(buf, sizeof(buf),
                  "quaternion norm is %.6g, expected a unit quaternion (within %g; check the "
                  "column order)",
                  n, kQuaternionNormTolerance);
    return Status::Error(at + buf);
  }
  return Eigen::Quaterniond(w / n, x / n, y / n, z / n);
}

std::size_t spreadEqualStamps(std::vector<Timestamp>* stamps, std::int64_t fallback_step_ns) {
  std::vector<Timestamp>& s = *stamps;
  std::size_t changed = 0;
  // The per-message step of the previous run of equal stamps, measured against the stamp
  // that followed it: (next - start) / length. Runs of one count too.
  std::int64_t previous_step = -1;
  std::size_t a = 0;
  while (a < s.size()) {
    std::size_t b = a + 1;
    while (b < s.size() && s[b] == s[a]) {
      ++b;
    }
    const std::size_t len = b - a;
    const Timestamp start = s[a];
    std::int64_t gap = -1;  // the time the run spreads over
    if (b < s.size() && s[b] > start) {
      gap = core::nanosecondsBetween(start, s[b]);
    } else {
      const std::int64_t step = previous_step > 0 ? previous_step : fallback_step_ns;
      // step * len, saturated: a huge previous step (a jump of centuries between two
      // stamps, found by fuzzing) must not overflow; the clamp below bounds it again.
      if (__builtin_mul_overflow(step, static_cast<std::int64_t>(len), &gap)) {
        gap = std::numeric_limits<std::int64_t>::max();
      }
    }
    // start + gap must stay a valid stamp (start + offset with offset < gap below).
    const std::int64_t room = start.nanoseconds() >= 0
                                  ? std::numeric_limits<std::int64_t>::max() - start.nanoseconds()
                                  : std::numeric_limits<std::int64_t>::max();
    gap = std::min(gap, room);
    if (len > 1) {
      for (std::size_t k = 1; k < len; ++k) {
        // k * gap / len without overflow for gaps up to ~1e9 s: split the division.
        const auto kk = static_cast<std::int64_t>(k), ll = static_cast<std::int64_t>(len);
        const std::int64_t offset = (gap / ll) * kk + ((gap % ll) * kk) / ll;
        s[a + k] = Timestamp(start.nanoseconds() + offset);
        ++changed;
      }
    }
    previous_step = gap / static_cast<std::int64_t>(len);
    a = b;
  }
  return changed;
}

Result<TrajectoryFormat> detectTrajectoryFormat(const std::string& text, const std::string& name) {
  LineSource lines = LineSource::fromText(text, name);
  return detectFormat(lines, name);
}

Result<Trajectory> parseTrajectory(const std::string& text, const std::string& name,
                                   const TrajectoryReadOptions& options,
                                   TrajectoryReadStats* stats) {
  const auto open = [&]() -> Result<LineSource> { return LineSource::fromText(text, name); };
  return parseFrom(open, name, options, stats);
}

Result<Trajectory> readTrajectory(const std::filesystem::path& path,
                                  const TrajectoryReadOptions& options,
                                  TrajectoryReadStats* stats) {
  // Plain, gzip or bzip2, by content; detection reads only up to the first record.
  const auto open = [&]() { return LineSource::open(path); };
  return parseFrom(open, path.string(), options, stats);
}

// ---- writers --------------------------------------------------------------------------

namespace {

// Trajectories can hold 10^6 poses: format them into a bounded buffer that
// goes to `sink` whenever it fills, instead of one string of the whole file.
constexpr std::size_t kFlushBytes = 1 << 20;

void tumLines(const Trajectory& trajectory, const AtomicFileSink& sink) {
  std::string out = "# timestamp tx ty tz qx qy qz qw\n";
  for (const core::StampedPose3& p : trajectory) {
    const Eigen::Vector3d& t = p.pose.translation();
    const Eigen::Quaterniond& q = p.pose.rotation();
    out += p.stamp.toString();
    for (double v : {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()}) {
      out += ' ';
      out += formatNumber(v);
    }
    out += '\n';
    if (out.size() >= kFlushBytes) {
      sink(out);
      out.clear();
    }
  }
  sink(out);
}

}  // namespace

std::string formatTum(const Trajectory& trajectory) {
  std::string out;
  tumLines(trajectory, [&](std::string_view piece) { out += piece; });
  return out;
}

std::string formatKitti(const Trajectory& trajectory) {
  std::string out;
  for (const core::StampedPose3& p : trajectory) {
    const Eigen::Matrix3d r = p.pose.rotationMatrix();
    const Eigen::Vector3d& t = p.pose.translation();
    for (int row = 0; row < 3; ++row) {
      for (int col = 0; col < 4; ++col) {
        if (row != 0 || col != 0) {
          out += ' ';
        }
        out += formatNumber(col < 3 ? r(row, col) : t(row));
      }
    }
    out += '\n';
  }
  return out;
}

std::string formatKittiTimes(const Trajectory& trajectory) {
  std::string out;
  for (const core::StampedPose3& p : trajectory) {
    out += p.stamp.toString();
    out += '\n';
  }
  return out;
}

Status writeTum(const std::filesystem::path& path, const Trajectory& trajectory) {
  return writeFileAtomicStreamed(path,
                                 [&](const AtomicFileSink& sink) { tumLines(trajectory, sink); });
}

Status writeKitti(const std::filesystem::path& path, const Trajectory& trajectory,
                  const std::filesystem::path& times_path) {
  if (Status s = writeFileAtomic(path, formatKitti(trajectory)); !s.ok()) {
    return s;
  }
  if (!times_path.empty()) {
    return writeFileAtomic(times_path, formatKittiTimes(trajectory));
  }
  return Status::Ok();
}

}  // namespace omnimapper::io
